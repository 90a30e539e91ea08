"""shipman — ship manoeuvring simulation and identification from sea trials.

Conventions (docs/index.md): earth frame NED (x north, y east), heading clockwise
from north, body x forward / y starboard, rudder positive turns the ship to
starboard, current *set* towards, wind *from*. SI units inside the package.
"""

__version__ = "0.1.0"
