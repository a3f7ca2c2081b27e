"""The rational function approximation of tabulated GAFs (seed 004, Karpel, Eq. 18).

``Q~(p) = A0 + A1 p + A2 p^2 + D (p I - R)^-1 E p`` with ``p = s b / V`` the nondimensional Laplace
variable (``p = i k`` on the imaginary axis, ``k = omega b / V``, ``b`` the semichord in m) and ``R``
a diagonal of negative lag roots (dimensionless, the same units as ``p``). All coefficients are real.
The number of aerodynamic lag states is the order of ``R``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError

__all__ = ["RationalFit", "lag_basis"]


def lag_basis(k, roots):
    """The lag functions ``g_m(k) = i k / (i k - r_m)`` (complex, shape ``(n_k, n_a)``)."""
    p = 1j * np.asarray(k, float).ravel()[:, None]
    return p / (p - np.asarray(roots, float).ravel()[None, :])


@dataclass
class RationalFit:
    """Coefficients of Eq. 18 plus the data they were fitted to.

    Attributes
    ----------
    A0, A1, A2 : array (n_rows, n_cols)
        Stiffness-, damping- and inertia-like aerodynamic coefficients (per unit dynamic pressure).
    D : array (n_rows, n_a)
    E : array (n_a, n_cols)
    R : array (n_a,)
        Diagonal of the lag-root matrix (negative, reduced-frequency units: a root ``r`` is the pole
        ``s = r V / b`` of the aerodynamic states).
    method : str
        ``"roger"`` or ``"minimum-state"``.
    semichord, mach : float
        Reference semichord b (m) and Mach number of the GAF data.
    partitions : dict
        Column partitions (``structural``, ``control``, ``gust``) of the GAF.
    k, Q, weights : arrays or None
        The tabulated data and the least-squares weights ``W_ijl`` of Eq. 31 (``None`` if loaded
        from a file).
    history : dict
        Fit diagnostics (iterations, weighted error before/after root optimisation, times).
    """

    A0: np.ndarray
    A1: np.ndarray
    A2: np.ndarray
    D: np.ndarray
    E: np.ndarray
    R: np.ndarray
    method: str = "minimum-state"
    semichord: float = 1.0
    mach: float = 0.0
    partitions: dict = field(default_factory=dict)
    k: np.ndarray | None = None
    Q: np.ndarray | None = None
    weights: np.ndarray | None = None
    row_names: list = field(default_factory=list)
    col_names: list = field(default_factory=list)
    history: dict = field(default_factory=dict)

    def __post_init__(self):
        for name in ("A0", "A1", "A2", "D", "E"):
            setattr(self, name, np.atleast_2d(np.asarray(getattr(self, name), float)))
        self.R = np.asarray(self.R, float).ravel()
        n_r, n_c = self.A0.shape
        if self.A1.shape != (n_r, n_c) or self.A2.shape != (n_r, n_c):
            raise InputError("RFA A1/A2 shape", (self.A1.shape, self.A2.shape), (n_r, n_c))
        n_a = self.R.size
        if self.D.size == 0:
            self.D = np.zeros((n_r, n_a))
        if self.E.size == 0:
            self.E = np.zeros((n_a, n_c))
        if self.D.shape != (n_r, n_a) or self.E.shape != (n_a, n_c):
            raise InputError("RFA D/E shape", (self.D.shape, self.E.shape),
                             f"D ({n_r}, {n_a}) and E ({n_a}, {n_c})")
        if np.any(self.R >= 0):
            raise InputError("RFA lag roots R", self.R.tolist(), "negative real numbers")
        if not self.partitions:
            self.partitions = {"structural": list(range(n_c))}

    # ------------------------------------------------------------------ evaluation
    @property
    def shape(self):
        return self.A0.shape

    @property
    def n_states(self):
        """Number of aerodynamic lag states (order of R)."""
        return int(self.R.size)

    @property
    def lag_roots(self):
        """The distinct lag roots (reduced-frequency units), in order of first appearance in R.

        Minimum-state: R itself. Roger: each root appears once per column in R; listed once here.
        """
        _, first = np.unique(np.round(self.R, 12), return_index=True)
        return self.R[np.sort(first)]

    def evaluate(self, k):
        """``Q~(ik)`` at reduced frequencies ``k`` (complex array ``(n_k, n_rows, n_cols)``)."""
        k = np.atleast_1d(np.asarray(k, float))
        g = lag_basis(k, self.R)
        p = 1j * k[:, None, None]
        lag = np.einsum("im,lm,mj->lij", self.D, g, self.E)
        return self.A0[None] + p * self.A1[None] + p ** 2 * self.A2[None] + lag

    def evaluate_s(self, s, speed):
        """``Q~(p)`` at complex Laplace values ``s`` (1/s) for airspeed ``speed`` (m/s)."""
        p = np.atleast_1d(np.asarray(s, complex)) * self.semichord / speed
        res = np.linalg.solve(p[:, None, None] * np.eye(self.n_states)[None] - np.diag(self.R)[None],
                              np.broadcast_to(self.E, (p.size,) + self.E.shape)) if self.n_states else None
        out = self.A0[None] + p[:, None, None] * self.A1[None] + p[:, None, None] ** 2 * self.A2[None]
        if res is not None:
            out = out + p[:, None, None] * (self.D[None] @ res)
        return out

    # ------------------------------------------------------------------ errors
    def _require_data(self):
        if self.Q is None or self.k is None:
            raise InputError("RationalFit data", None, "a fit that still holds its tabulated GAF (k, Q)")

    @property
    def relative_error(self):
        """``||Q~ - Q||_F / ||Q||_F`` over all tabulated k (unweighted)."""
        self._require_data()
        return float(np.linalg.norm(self.evaluate(self.k) - self.Q) / np.linalg.norm(self.Q))

    @property
    def total_error(self):
        """The weighted total error of Eq. 31 (with the weights used in the fit)."""
        self._require_data()
        w = 1.0 if self.weights is None else self.weights
        return float(np.sqrt(np.sum(np.abs((self.evaluate(self.k) - self.Q) * w) ** 2)))

    @property
    def term_errors(self):
        """Per-term error ``max_l |Q~_ij - Q_ij| / max_l |Q_ij|`` (array ``(n_rows, n_cols)``).

        Terms whose peak is below 1e-6 of the largest term are measured against that largest term.
        """
        self._require_data()
        err = np.abs(self.evaluate(self.k) - self.Q).max(axis=0)
        peak = np.abs(self.Q).max(axis=0)
        return err / np.maximum(peak, 1e-6 * peak.max())

    @property
    def static_errors(self):
        """Error at k = 0 of every column: ``max_i |Q~_ij(0) - Q_ij(0)| / max_i |Q_ij(0)|``.

        The static force of a column (a control deflection, a gust angle) sets static aeroelastic
        responses and quasi-static gust loads. Array ``(n_cols,)``; ``None`` if k = 0 is not
        tabulated. Columns whose static force is below 1e-12 of the largest are measured against
        the largest.
        """
        self._require_data()
        if self.k[0] != 0.0:
            return None
        err = np.abs(self.evaluate([0.0])[0] - self.Q[0]).max(axis=0)
        peak = np.abs(self.Q[0]).max(axis=0)
        return err / np.maximum(peak, max(1e-12 * peak.max(), 1e-300))

    @property
    def max_term_error(self):
        """The largest per-term error (see :attr:`term_errors`)."""
        return float(self.term_errors.max())

    @property
    def max_term_location(self):
        """``(row name, column name, k)`` where the largest per-term error occurs."""
        te = self.term_errors
        i, j = np.unravel_index(np.argmax(te), te.shape)
        l = int(np.argmax(np.abs(self.evaluate(self.k)[:, i, j] - self.Q[:, i, j])))
        rn = self.row_names[i] if self.row_names else f"row{i + 1}"
        cn = self.col_names[j] if self.col_names else f"col{j + 1}"
        return rn, cn, float(self.k[l])

    # ------------------------------------------------------------------ loads (Eq. 40)
    def loads_fit(self, load_gaf, weights=None, constraints=None):
        """Rational approximation of integrated load GAFs ``Q_L`` sharing this fit's ``R`` and ``E``.

        One ``E -> D`` least-squares step (seed 004, after Eq. 40) gives loads-related ``A0, A1, A2, D``
        without adding states. ``load_gaf`` has the same columns and k as this fit's data and one
        row per section load. ``constraints`` as for :func:`aerotrim.rfa.minimum_state` (default:
        ``Q~(0) = Q(0)`` on every column if control or gust columns are present). Returns a :class:`RationalFit` with this
        ``R`` and ``E``.
        """
        from .lsq import Problem, solve_left
        from .minimum_state import free_terms, resolve_constraints
        prob = Problem(load_gaf.k, load_gaf.Q, weights, constraints=resolve_constraints(load_gaf, constraints),
                       free=free_terms(load_gaf))
        D, A = solve_left(prob, self.E, self.R)
        return RationalFit(A[0], A[1], A[2], D, self.E, self.R, method=self.method + "-loads",
                           semichord=self.semichord, mach=self.mach, partitions=dict(self.partitions),
                           k=load_gaf.k, Q=load_gaf.Q, row_names=list(load_gaf.row_names),
                           col_names=list(load_gaf.col_names))

    # ------------------------------------------------------------------ I/O and display
    def save(self, path):
        """Write ``.npz`` with exactly the arrays ``A0, A1, A2, D, E, R`` of Eq. 18."""
        np.savez(path, A0=self.A0, A1=self.A1, A2=self.A2, D=self.D, E=self.E, R=self.R)

    @classmethod
    def load(cls, path, semichord=1.0, partitions=None):
        """Read a fit written by :meth:`save` (``semichord`` in m is not stored in the file)."""
        with np.load(path) as d:
            missing = {"A0", "A1", "A2", "D", "E", "R"} - set(d.files)
            if missing:
                raise InputError(f"RFA file {path}", sorted(d.files), "arrays A0, A1, A2, D, E, R")
            return cls(d["A0"], d["A1"], d["A2"], d["D"], d["E"], d["R"], method="loaded",
                       semichord=semichord, partitions=partitions or {})

    def to_dict(self):
        """JSON-ready summary (keys of ``aerotrim rfa --json``)."""
        d = {"method": self.method, "n_states": self.n_states, "lag_roots": self.lag_roots.tolist()}
        if self.Q is not None:
            d["relative_error"] = self.relative_error
            d["max_term_error"] = self.max_term_error
            d["max_term_location"] = list(self.max_term_location)
            se = self.static_errors
            if se is not None:
                names = self.col_names or [f"col{j + 1}" for j in range(se.size)]
                d["static_errors"] = {str(n): float(e) for n, e in zip(names, se)}
        for key in ("weighted_error_start", "weighted_error_optimised", "iterations", "fit_time"):
            if key in self.history:
                d[key] = self.history[key]
        return d

    def __str__(self):
        lines = [f"Rational function approximation ({self.method}): {self.n_states} lag states, "
                 f"{self.shape[0]} x {self.shape[1]} terms",
                 "  lag roots " + ", ".join(f"{r:.4g}" for r in self.R)]
        if self.Q is not None:
            rn, cn, kk = self.max_term_location
            lines.append(f"  relative error ||Q~-Q||/||Q||  {self.relative_error:.3e}")
            lines.append(f"  largest term error            {self.max_term_error:.3e} "
                         f"(term {rn}/{cn} at k = {kk:.3g})")
            se = self.static_errors
            if se is not None:
                names = self.col_names or [f"col{j + 1}" for j in range(se.size)]
                lines.append("  error at k = 0 per column     " + ", ".join(
                    f"{n} {e:.1e}" for n, e in zip(names, se)))
        if "weighted_error_start" in self.history and "weighted_error_optimised" in self.history:
            lines.append(f"  root optimisation: weighted error {self.history['weighted_error_start']:.4e}"
                         f" -> {self.history['weighted_error_optimised']:.4e}")
        return "\n".join(lines)

    def plot(self, term=None, path=None, k_fine=None):
        """Plot a term's fit against the data: real and imaginary parts over k.

        Parameters
        ----------
        term : (int, int) or None
            ``(row, col)``; default the term with the largest error.
        path : str or None
            Save the figure there (Agg backend).
        """
        import matplotlib
        if path is not None:
            matplotlib.use("Agg", force=False)
        import matplotlib.pyplot as plt
        self._require_data()
        if term is None:
            te = self.term_errors
            term = np.unravel_index(np.argmax(te), te.shape)
        i, j = map(int, term)
        kf = np.linspace(0.0, self.k.max(), 400) if k_fine is None else np.asarray(k_fine)
        qf = self.evaluate(kf)[:, i, j]
        fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4))
        ax1.plot(self.k, self.Q[:, i, j].real, "o", label="data")
        ax1.plot(kf, qf.real, "-", label=f"fit ({self.method}, {self.n_states} states)")
        ax2.plot(self.k, self.Q[:, i, j].imag, "o")
        ax2.plot(kf, qf.imag, "-")
        ax1.set_xlabel("reduced frequency k")
        ax2.set_xlabel("reduced frequency k")
        rn = self.row_names[i] if self.row_names else f"row{i + 1}"
        cn = self.col_names[j] if self.col_names else f"col{j + 1}"
        ax1.set_ylabel(f"Re Q[{rn}, {cn}]")
        ax2.set_ylabel(f"Im Q[{rn}, {cn}]")
        ax1.legend(fontsize=8)
        fig.tight_layout()
        if path is not None:
            fig.savefig(path, dpi=110)
        return fig
