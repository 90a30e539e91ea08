"""Sensitivity of the fit objective to each coefficient, and identifiability.

The paper's measure (Tran et al. 2014, eqs. 14-15): with the coefficients
normalised by their reference values, alpha~_i = alpha_i / alpha_i,ref, the
gradient of the objective F = 1/2 |r|^2 is g~_i = alpha_i,ref dF/d alpha_i;
coefficients with |g~_i| / max_j |g~_j| > eta (0.1) are *sensitive*.  It is
computed per trial and for all trials together.

Beyond the paper: the gradient vanishes where the reference model already
matches the data, so shipman also reports the *output* sensitivity, the norm
of each normalised Jacobian column |alpha_i,ref dr/d alpha_i| (how much the
simulated trajectory moves per relative change of the coefficient), and the
identifiability of a set of coefficients from the normalised sensitivity
matrix (Brun, Reichert and Künsch 2001, Water Resour. Res. 37(4):1015-1030):
its singular values (directions the data cannot see), the collinearity index
gamma = 1/min singular value of the unit-column matrix (gamma > ~15: not
identifiable together), and the parameter correlations it predicts.  The
per-trial initial-state corrections are projected out first (they are
estimated along with the coefficients).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .problem import FD_STEP, FitProblem, Request, refuse_all_diverged

COLLINEARITY_LIMIT = 15.0


@dataclass
class SensitivityResult:
    names: list
    reference: np.ndarray
    gradient: dict            # trial name or 'combined' -> normalised |gradient| (max = 1)
    output: dict              # trial name or 'combined' -> normalised output sensitivity
    selected: list
    suggested: list
    threshold: float
    measure: str
    identifiability: dict = field(default_factory=dict)
    cost: float = 0.0
    confounded: dict = field(default_factory=dict)   # name -> the one it cannot be told from
    warnings: list = field(default_factory=list)     # replays that diverged (some trials)

    @property
    def auto(self) -> list:
        """The ``--params auto`` set: the sensitive coefficients that the trials can
        tell apart (:attr:`suggested`, collinearity index <= :data:`COLLINEARITY_LIMIT`)."""
        return [n for n in self.suggested if n not in self.confounded]


def _normalised_jacobian(problem: FitProblem, x):
    """Residuals and normalised coefficient Jacobian at ``x``, and warnings: refused
    (:func:`~shipman.analysis.problem.refuse_all_diverged`, as ``identify`` refuses) when
    every trial's replay diverges there, whose residuals are the divergence penalty;
    each trial whose replay, or a perturbed replay, diverged is named."""
    ev = problem.evaluate([Request(x, columns=problem.all_columns())])[0]
    where = problem.divergences(ev)
    rows = refuse_all_diverged([td.name for td in problem.data], where)
    warnings = [f"{d['trial']}: {d['reason']}: its sensitivities are the divergence "
                f"penalty's" for d in rows]
    for k, cols in ev.fd_diverged.items():
        if problem.data[k].name not in where:
            warnings.append(f"{problem.data[k].name}: the replay diverged with "
                            + ", ".join(problem.names[c] for c in cols)
                            + f" perturbed (by {FD_STEP:g} of its scale): those sensitivities "
                              "are the divergence penalty's")
    r, J = ev.r, ev.J
    nc = problem.n_coef
    Jc = J[:, :nc] * problem.theta0[None, :]        # d r / d log(alpha) at the reference
    zero = problem.theta0 == 0
    Jc[:, zero] = J[:, :nc][:, zero] * problem.cscale[zero][None, :]
    N = J[:, nc:] * problem.scale[nc:][None, :]
    if N.shape[1]:
        Q, _ = np.linalg.qr(N)
        Jc = Jc - Q @ (Q.T @ Jc)
    return r, Jc, warnings


def identifiability(Jc: np.ndarray, names: list) -> dict:
    """Singular values, collinearity index and predicted correlations of a set."""
    norms = np.linalg.norm(Jc, axis=0)
    ok = norms > 0
    U = Jc[:, ok] / norms[ok]
    sv = np.linalg.svd(U, compute_uv=False) if U.shape[1] else np.zeros(0)
    gamma = float(1 / sv[-1]) if sv.size and sv[-1] > 0 else math.inf
    corr = None
    if U.shape[1]:
        A = U.T @ U
        try:
            C = np.linalg.pinv(A, rcond=1e-12)
            d = np.sqrt(np.clip(np.diag(C), 1e-300, None))
            corr = C / np.outer(d, d)
        except np.linalg.LinAlgError:
            corr = None
    used = [n for n, k in zip(names, ok) if k]
    out = {"parameters": used, "singular_values": sv.tolist(),
           "condition_number": float(sv[0] / sv[-1]) if sv.size and sv[-1] > 0 else math.inf,
           "collinearity_index": gamma,
           "unidentifiable": [n for n, k in zip(names, ok) if not k]}
    if corr is not None:
        pairs = []
        for i in range(len(used)):
            for j in range(i + 1, len(used)):
                if abs(corr[i, j]) > 0.9:
                    pairs.append({"a": used[i], "b": used[j], "correlation": float(corr[i, j])})
        out["strong_correlations"] = sorted(pairs, key=lambda p: -abs(p["correlation"]))
        out["correlation"] = corr.tolist()
    return out


def well_conditioned_subset(Jc, names, order, limit=COLLINEARITY_LIMIT) -> list:
    """Greedy: add coefficients in ``order`` while the collinearity index stays <= limit."""
    chosen = []
    norms = np.linalg.norm(Jc, axis=0)
    for i in order:
        if norms[i] <= 0:
            continue
        trial = chosen + [i]
        U = Jc[:, trial] / norms[trial]
        sv = np.linalg.svd(U, compute_uv=False)
        if sv[-1] > 0 and 1 / sv[-1] <= limit:
            chosen = trial
    return [names[i] for i in chosen]


def sensitivity(problem: FitProblem, threshold: float = 0.1, measure: str = "gradient") -> SensitivityResult:
    """Normalised sensitivities of all of ``problem``'s coefficients at the reference.

    ``measure`` picks what the threshold applies to: ``gradient`` (the
    paper's) or ``output``.
    """
    x = problem.x_init
    r, Jc, warnings = _normalised_jacobian(problem, x)
    names = list(problem.coefficients)
    blocks = []
    a = 0
    for td in problem.data:
        m = td.n_residuals if problem.objective == "weighted" else None
        nch = (3 if problem.objective == "weighted" else (2 if problem.objective == "position" else 1))
        nch += 1 if td.has_speed else 0
        m = nch * td.idx.size
        blocks.append((td.name, a, a + m))
        a += m
    grad, outp = {}, {}

    def norm(v):
        mx = float(np.max(np.abs(v))) if v.size else 0.0
        return np.abs(v) / mx if mx > 0 else np.zeros_like(v)

    for name, a, b in blocks:
        grad[name] = norm(Jc[a:b].T @ r[a:b])
        outp[name] = norm(np.linalg.norm(Jc[a:b], axis=0))
    grad["combined"] = norm(Jc.T @ r)
    outp["combined"] = norm(np.linalg.norm(Jc, axis=0))
    key = grad if measure == "gradient" else outp
    sel_idx = [i for i in np.argsort(-key["combined"]) if key["combined"][i] > threshold]
    selected = [names[i] for i in sel_idx]
    suggested = well_conditioned_subset(Jc, names, sel_idx)
    ident = {"selected": identifiability(Jc[:, sel_idx], selected) if sel_idx else {},
             "suggested": identifiability(Jc[:, [names.index(n) for n in suggested]], suggested)
             if suggested else {}}
    return SensitivityResult(names=names, reference=problem.theta0, gradient=grad, output=outp,
                             selected=selected, suggested=suggested, threshold=threshold,
                             measure=measure, identifiability=ident, cost=0.5 * float(r @ r),
                             confounded=_confounded(Jc, names, sel_idx), warnings=warnings)


def _confounded(Jc, names, order, limit=0.999) -> dict:
    """Coefficients (in ``order``) whose normalised column is, to within
    ``limit``, a multiple of a higher-ranked one's: the trials cannot tell them
    apart at all (e.g. a shallow-water term at a single depth)."""
    out = {}
    norms = np.linalg.norm(Jc, axis=0)
    for a_i, i in enumerate(order):
        for j in order[:a_i]:
            if names[j] in out or norms[i] == 0 or norms[j] == 0:
                continue
            c = abs(float(Jc[:, i] @ Jc[:, j]) / (norms[i] * norms[j]))
            if c > limit:
                out[names[i]] = names[j]
                break
    return out
