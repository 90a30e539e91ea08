"""Column layouts shared by the compiled replay kernel and its NumPy-side packing.

The kernel (:mod:`shipman.kernels.jit`) reads each batch member's prepared
parameters from one row of a float64 matrix; these tuples name the columns.
They live here, apart from the jitted code, so that packing and the support
check import no numba.
"""

from __future__ import annotations

#: model codes of the kernel
TANKER, MMG, MMG4 = 0, 1, 2

#: MMG coefficients and geometry after :meth:`shipman.models.mmg.MMG.prepare`
#: (depth folded in), in the kernel's column order
MMG_KEYS = ("L", "T", "rho", "R0", "Xvv", "Xvr", "Xrr", "Xvvvv",
            "Yv", "Yr", "Yvvv", "Yvvr", "Yvrr", "Yrrr",
            "Nv", "Nr", "Nvvv", "Nvvr", "Nvrr", "Nrrr",
            "xP", "wP0", "C1", "C2_plus", "C2_minus", "side_asymmetry",
            "DP", "k0", "k1", "k2", "tP", "HR", "kappa", "epsilon",
            "gammaR_minus", "gammaR_plus", "lR", "AR", "f_alpha", "tR", "aH", "xR", "xH")
#: the inverted mass matrix of :meth:`shipman.models.mmg.MMG.inertia`
MMG_INERTIA_KEYS = ("m_mx", "m_my", "xGm", "inv_m_mx", "a11_det", "a12_det", "a22_det")
#: constants of :mod:`shipman.physics.hull`, passed per call (not frozen into the cache)
MMG_HULL_CONSTANTS = ("EPS_R", "U_FLOOR_FROUDE", "U_SIGN_FROUDE", "G")
MMG_COLUMNS = MMG_KEYS + MMG_INERTIA_KEYS + MMG_HULL_CONSTANTS

#: the Son & Nomoto hull coefficients of :func:`shipman.physics.hull.son_nomoto_hull_forces`
#: (the order of ``hull.SON_NOMOTO_HULL_KEYS``: X terms, then Y, K, N by the monomials
#: of ``hull._SN_TERMS``; checked in :mod:`shipman.kernels.jit`)
MMG4_HULL_KEYS = ("Xuu", "Xvr", "Xvv", "Xrr", "Xphiphi") + tuple(
    f"{f}{k}" for f in "YKN" for k in ("v", "r", "p", "phi", "vvv", "rrr", "vvr", "vrr",
                                       "vvphi", "vphiphi", "rrphi", "rphiphi"))
#: the propeller and rudder terms of :meth:`shipman.models.mmg4.MMG4.forces` after
#: :meth:`~shipman.models.mmg4.MMG4.prepare` (depth folded in), in the kernel's order
MMG4_KEYS = ("L", "rho") + MMG4_HULL_KEYS + (
    "wP0", "tau", "xP", "cpv", "cpr", "DP", "k0", "k1", "k2", "tP", "kappa", "epsilon",
    "gamma", "cRr", "cRrrr", "cRrrv", "AR", "f_alpha", "cRX", "aH", "xR", "xH", "zR")
#: constant terms of MMG4.forces (roll restoring rho g V GM, roll damping) and of
#: MMG4.solve (the mass terms of its right-hand side and the inverse of its mass matrix,
#: row-major ``Minv<i><j>`` in the order v, p, r), computed by
#: :func:`shipman.kernels.pack.mmg4_constants`
MMG4_CONSTANT_KEYS = ("c44", "damping", "m_mx", "m_my", "mxlxL", "xGm") + tuple(
    f"Minv{i}{j}" for i in range(3) for j in range(3))
#: constants of :mod:`shipman.physics.hull`, passed per call
MMG4_HULL_CONSTANTS = ("EPS_R", "U_FLOOR_FROUDE", "G")
MMG4_COLUMNS = MMG4_KEYS + MMG4_CONSTANT_KEYS + MMG4_HULL_CONSTANTS

#: the Van Berlekom & Goddard thrust and rudder-inflow terms after
#: :meth:`shipman.models.vbg_tanker.VBGTanker.prepare`; then its coefficient matrix
#: ``C`` (3 x 12, row-major) from column :data:`TANKER_C` and ``inv_mass`` (3) from
#: column :data:`TANKER_INV_MASS`
TANKER_KEYS = ("T_uu", "T_un", "T_nn", "cun", "cnn")
TANKER_C = len(TANKER_KEYS)
TANKER_INV_MASS = TANKER_C + 36
TANKER_COLUMNS = TANKER_INV_MASS + 3

#: columns of a member's time grid (n_grid, k) on the half steps: the imposed rudder
#: angle and propeller speed, the summed current and its rate; the winds' columns follow
GRID_DELTA, GRID_N, GRID_VX, GRID_VY, GRID_AX, GRID_AY = range(6)
GRID_WINDS = 6

#: force-effect kinds of the kernel
STEADY_FORCE, WIND, WAVES = 0, 1, 2
#: columns of a member's effect table (n_effects, k): the kind; for a wind the grid
#: columns of its true speed and direction, whether its loads are tabulated (a logged
#: apparent wind) and the grid column of those 4 loads, its scale; for a steady force
#: its north and east components; for a wind whether its loads are those beyond the
#: loads of the ship's own motion through still air (``Wind(beyond_still_air=True)``:
#: 1.0, else 0.0); then the windage (:data:`WINDAGE_KEYS`)
(EFF_KIND, EFF_SPEED, EFF_FROM, EFF_APPARENT, EFF_LOADS, EFF_SCALE, EFF_FX, EFF_FY,
 EFF_STILL, EFF_WINDAGE) = range(10)

#: Blendermann windage of :class:`shipman.environment.wind.Windage`, in column order
WINDAGE_KEYS = ("rho_air", "AF_m2", "AL_m2", "Loa_m", "sL_m", "sH_m", "CDt", "CDl_AF_bow",
                "CDl_AF_stern", "delta", "kappa")
EFF_COLUMNS = EFF_WINDAGE + len(WINDAGE_KEYS)
#: columns of a waves effect's row (kind WAVES; its scale in EFF_SCALE): the offset of the
#: effect's block in the wave data array, the member's wave direction (from) [rad], the
#: factor of its added-resistance coefficient in the surge drift (``-rho g H^2 B^2/L``,
#: semi-empirical) and the factor of its drift integrals or table coefficients
#: (``1/2 rho g zeta_a^2 alpha / H^2 H^2``, or ``rho g zeta_a^2/H^2 H^2 B^2``), each
#: computed as :meth:`shipman.environment.waves.Waves.drift_force` computes it
EFF_WAVE_DATA, EFF_WAVE_FROM, EFF_WAVE_QX, EFF_WAVE_Q = range(EFF_WINDAGE, EFF_WINDAGE + 4)

#: drift methods of :class:`shipman.environment.waves.Waves` (``method_used``)
WAVE_TABLE, WAVE_ASYMPTOTIC, WAVE_SEMI_EMPIRICAL = 0, 1, 2
WAVE_METHODS = {"table": WAVE_TABLE, "asymptotic": WAVE_ASYMPTOTIC,
                "semi-empirical": WAVE_SEMI_EMPIRICAL}
#: the header of a waves effect's block in the wave data array (one block per effect,
#: shared by the members): the method; the number and offset of the asymptotic drift's
#: pieces in the encounter angle (:class:`~shipman.environment.waves.DriftPieces`: their
#: ``n_piece`` starts, then their ``coef`` as ``n_piece`` rows of 9); of the added
#: resistance's frequencies (2 arrays of ``n_omega``: omega, weight); of the table's
#: encounter angles (4 arrays of ``n_chi``: chi, then the C_XW, C_YW, C_NW columns at the
#: waves' lambda/L); then the length and the run constants of
#: :mod:`shipman.physics.added_resistance` for the hull
WAVE_KEYS = ("method", "n_piece", "piece", "n_omega", "omega", "n_chi", "chi",
             "L", "g", "sqrt_gL", "two_pi_g", "CB", "T_max", "E1", "E2", "cos_E1", "cos_E2",
             "inv_2_5L", "a1_base", "ratio_087_CB", "log_087_CB", "k_omega_bar", "d_lo", "d_hi",
             "shape_factor", "reflection_factor", "fine_stern")

#: failure codes of the kernel (0: none)
ABSURD, INVALID = 1, 2
