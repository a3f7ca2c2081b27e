"""The solution of a manoeuvre: trajectories, interpolation, verification, plots."""

from __future__ import annotations

import numpy as np

from ..results import Record
from ..errors import InputError
from .methods import lagrange_basis
from .simulate import PiecewiseSimulator
from .stage import split_derivative

__all__ = ["ManoeuvreSolution"]


class ManoeuvreSolution(Record):
    """Optimal trajectories of a :class:`~aerotrim.ocp.Manoeuvre`.

    Attributes
    ----------
    final_time : float
        T (s).
    times : ndarray (N + 1,)
        Control grid (s).
    objective : float
    stats : dict
        ``status`` (Ipopt return status), ``success``, ``iterations``, ``solve_time`` (s, Ipopt
        wall time), ``build_time`` (s), ``n_variables``, ``n_constraints``, ``objective``.
    max_defect : float
        Largest difference between the solution's node states and a CVODES re-simulation of the
        optimal controls from the initial state, each state divided by its scale (NaN before
        :meth:`verify`).
    verification : dict
        ``max_defect``, ``worst_state``, ``path_violation`` and ``bound_violation`` (largest
        excess over a path constraint or a state bound along the re-simulation).
    """

    record_kind = "manoeuvre"

    def __init__(self, transcription, out, info):
        tr = self.transcription = transcription
        self.method = tr.method
        self.stage = tr.stage
        self.model = tr.ocp.model
        self.w, self.lam_x, self.lam_g = out["x"], out["lam_x"], out["lam_g"]
        self.final_time, self.Z, self.V, self.Zc, self.xdot_end = tr.unpack(self.w)
        self.N = tr.N
        self.times = self.final_time * np.arange(self.N + 1) / self.N
        self.p = tr.ocp.parameter_values
        self.stats = dict(info)
        self.stats["final_time"] = self.final_time
        self.objective = info["objective"]
        self.status = info["status"]
        self.success = info["success"]
        self.iterations = info["iterations"]
        self.max_defect = float("nan")
        self.verification = {}

    # ------------------------------------------------------------------ dense trajectories
    def _interval(self, t):
        t = np.clip(np.asarray(t, float), 0.0, self.final_time)
        h = self.final_time / self.N
        k = np.minimum((t / h).astype(int), self.N - 1)
        return k, t / h - k

    def _z_dense(self, t):
        """Augmented states at times t: collocation polynomials, or integration of each interval."""
        t = np.atleast_1d(np.asarray(t, float))
        k, tau = self._interval(t)
        out = np.empty((self.stage.nz, t.size))
        if self.transcription.d:
            d, nz = self.transcription.d, self.stage.nz
            L = lagrange_basis(self.method.tau, tau)
            for i in range(t.size):
                nodes = np.column_stack([self.Z[:, k[i]], self.Zc[:, k[i]].reshape(nz, d, order="F")])
                out[:, i] = nodes @ L[i]
            return out
        F = self.transcription.interval_function
        h = self.final_time / self.N
        for i in range(t.size):
            if tau[i] <= 1e-12:
                out[:, i] = self.Z[:, k[i]]
                continue
            r = F(self.Z[:, k[i]], self.V[:, k[i]], self.p, k[i] * h, tau[i] * h, self.final_time)
            out[:, i] = np.array(r[0]).ravel()
        return out

    def _v_dense(self, t):
        k, _ = self._interval(t)
        return self.V[:, np.atleast_1d(k)]

    def _z_at(self, t, names):
        """States ``names`` of another stage at times t (a warm start): a derivative of a control
        that was this solution's decision comes from the decisions, one it did not have is 0."""
        Z = self._z_dense(t)
        if list(names) == self.stage.z_names:
            return Z
        out = np.zeros((len(names), Z.shape[1]))
        for i, n in enumerate(names):
            if n in self.stage.z_names:
                out[i] = Z[self.stage.z_names.index(n)]
            elif n in self.stage.v_names:
                out[i] = self._v_dense(t)[self.stage.v_names.index(n)]
        return out

    def _v_at(self, t, v_names, control_names):
        V = self._v_dense(t)
        if v_names == self.stage.v_names:
            return V
        out = np.zeros((len(v_names), V.shape[1]))
        for i, n in enumerate(v_names):
            if n in self.stage.v_names:
                out[i] = V[self.stage.v_names.index(n)]
            elif n in self.stage.z_names:   # a control or derivative that is a state here
                out[i] = self._z_dense(t)[self.stage.z_names.index(n)]
            else:                           # a derivative this solution did not have
                out[i] = 0.0
        return out

    # ------------------------------------------------------------------ sampling
    def sample(self, name, grid="control", refine=10):
        """Time history of a state, control, rate or output.

        Parameters
        ----------
        name : str
            A state, control or output name of the model, or a derivative of a rate-limited or
            smooth control (``"rate of <control>"``, ``"jerk of <control>"``).
        grid : {"control", "fine", "simulation"}
            ``"control"``: the N + 1 interval boundaries (controls piecewise constant, the last
            value repeated); ``"fine"``: ``refine`` points per interval using the method's own
            interpolation (collocation polynomials, or integration across each interval);
            ``"simulation"``: the verification re-simulation (after :meth:`verify`).

        Returns
        -------
        t : ndarray
            Times (s).
        values : ndarray
        """
        if grid == "control":
            t = self.times
            Z = self.Z
            V = np.column_stack([self.V, self.V[:, -1]])
        elif grid in ("fine", "integrator"):
            h = self.final_time / self.N
            t = np.concatenate([k * h + h * np.arange(refine) / refine for k in range(self.N)]
                               + [[self.final_time]])
            Z, V = self._z_dense(t), self._v_dense(t)
            V[:, -1] = self.V[:, -1]
        elif grid == "simulation":
            if "times" not in self.verification:
                self.verify()
            t, Z = self.verification["times"], self.verification["states"]
            k, _ = self._interval(t)
            V = self.V[:, np.minimum(k, self.N - 1)]
        else:
            raise InputError("grid", grid, "'control', 'fine' or 'simulation'")
        return t, self._values(name, Z, V)

    def _values(self, name, Z, V):
        S = self.stage
        if name in S.v_names and name not in S.z_names:
            return V[S.v_names.index(name)].copy()
        if name in S.z_names:
            return Z[S.z_names.index(name)].copy()
        if name in self.model.output_names:
            Y = np.array(S.outputs.map(Z.shape[1])(Z, V, np.tile(self.p[:, None], (1, Z.shape[1]))))
            return Y[self.model.output_index(name)]
        if name in self.model.parameter_names:
            return np.full(Z.shape[1], self.p[self.model.parameter_index(name)])
        raise InputError("signal", name, f"a state, control or output: {self.model.signal_names}")

    def value(self, name, at="end"):
        """A signal's value at ``"start"`` or ``"end"``."""
        _, v = self.sample(name)
        return float(v[0] if at == "start" else v[-1])

    # ------------------------------------------------------------------ verification
    def verify(self, points=10, tolerance=1e-10):
        """Re-simulate the optimal controls with CVODES and measure the state defect.

        The simulation starts from the solution's initial state and runs through all intervals
        with the piecewise-constant optimal decisions (it is not reset at the nodes), so
        ``max_defect`` is the accumulated discretisation error of the whole trajectory, in units
        of each state's scale. CVODES integrates the scaled states, so ``tolerance`` is relative
        and, in units of each state's scale, absolute: the simulation error is well below the
        defect it measures for strains of 1e-7 as for positions of 1e3 m. Path constraints and
        state bounds are checked at ``points`` instants per interval of the simulation.
        """
        S = self.stage
        sim = PiecewiseSimulator(S.f, points=points, tolerance=tolerance, scale=S.z_scale)
        t, Zs = sim.run(self.Z[:, 0], self.V, self.p, self.times)
        nodes = Zs[:, ::points]
        err = np.abs(nodes - self.Z) / S.z_scale[:, None]
        j = int(np.unravel_index(np.argmax(err), err.shape)[0])
        k = np.minimum((np.arange(t.size) - 1) // points, self.N - 1)
        k = np.maximum(k, 0)
        Vs = self.V[:, k]
        path_violation = 0.0
        if S.ng:
            G = np.array(S.path.map(t.size)(t[None, :], Zs, Vs, np.tile(self.p[:, None], (1, t.size)),
                                            self.final_time))
            exc = np.maximum(S.path_lower[:, None] - G, G - S.path_upper[:, None])
            path_violation = float(np.max(np.where(np.isfinite(exc), exc, -np.inf)))
        bexc = np.maximum(S.z_lower[:, None] - Zs, Zs - S.z_upper[:, None]) / S.z_scale[:, None]
        self.verification = {"max_defect": float(err.max()), "worst_state": S.z_names[j],
                             "path_violation": path_violation,
                             "bound_violation": float(np.max(bexc)), "times": t, "states": Zs}
        self.max_defect = float(err.max())
        self.stats["max_defect"] = self.max_defect
        return self.max_defect

    # ------------------------------------------------------------------ output
    def to_dict(self):
        """Summary for JSON: status, final_time, objective, iterations, solve_time, max_defect."""
        return {"status": self.status, "final_time": self.final_time, "objective": self.objective,
                "iterations": self.iterations, "solve_time": self.stats["solve_time"],
                "max_defect": self.max_defect}

    def save(self, path):
        """Write the control-grid trajectories (and fine states) to an ``.npz`` file."""
        data = {"times": self.times, "final_time": self.final_time, "objective": self.objective}
        for name in self.stage.z_names + self.stage.v_names + self.model.output_names:
            data[name.replace(" ", "_")] = self.sample(name)[1]
        np.savez(path, **data)

    def plot(self, path=None, signals=None, refine=5):
        """Plot time histories (states, controls, chosen outputs); save to ``path`` if given.

        Returns the matplotlib Figure.
        """
        import matplotlib
        if path is not None and matplotlib.get_backend().lower() not in ("agg", "pdf", "svg"):
            matplotlib.use("Agg", force=True)
        import matplotlib.pyplot as plt
        names = list(signals) if signals is not None else self.stage.z_names + [
            n for n in self.stage.v_names if n not in self.stage.z_names]
        ncol = 3 if len(names) > 4 else 1
        nrow = -(-len(names) // ncol)
        fig, axes = plt.subplots(nrow, ncol, figsize=(4.2 * ncol, 1.9 * nrow + 0.6), sharex=True,
                                 squeeze=False)
        for ax, name in zip(axes.ravel(), names):
            t, y = self.sample(name, grid="fine", refine=refine)
            is_control = name in self.stage.v_names and name not in self.stage.z_names
            ax.step(t, y, where="post") if is_control else ax.plot(t, y)
            unit = _unit(self.model, name)
            ax.set_ylabel(f"{name} [{unit}]", fontsize=8)
            ax.grid(True, alpha=0.3)
        for ax in axes.ravel()[len(names):]:
            ax.set_visible(False)
        for ax in axes[-1]:
            ax.set_xlabel("t [s]")
        fig.suptitle(f"{self.model.name}: T = {self.final_time:.3f} s, {self.method!r}", fontsize=9)
        fig.tight_layout()
        if path is not None:
            fig.savefig(path, dpi=110)
            plt.close(fig)
        return fig

    def __str__(self):
        s = self.stats
        lines = [repr(self),
                 f"  {self.method!r}: {s['n_variables']} variables, {s['n_constraints']} constraints, "
                 f"build {s['build_time']:.2f} s",
                 f"  {'signal':<18s} {'start':>12s} {'end':>12s} {'min':>12s} {'max':>12s}  unit"]
        for name in self.stage.z_names + [n for n in self.stage.v_names if n not in self.stage.z_names]:
            _, y = self.sample(name)
            unit = _unit(self.model, name)
            lines.append(f"  {name:<18s} {y[0]:12.6g} {y[-1]:12.6g} {y.min():12.6g} {y.max():12.6g}  {unit}")
        return "\n".join(lines)

    def __repr__(self):
        return (f"ManoeuvreSolution({self.status}, T = {self.final_time:.4f} s, objective = "
                f"{self.objective:.6g}, {self.iterations} iterations, "
                f"{self.stats['solve_time']:.2f} s, max defect {self.max_defect:.2e})")


def _unit(model, name):
    """Unit of a signal or of a control's derivative (``"rate of flap"``: rad/s)."""
    order, base = split_derivative(name)
    unit = model.signal(base).unit
    return unit if order == 0 else unit + ("/s" if order == 1 else f"/s^{order}")
