"""Rational function approximation: Roger and minimum-state fits (seed 004, Karpel, Eqs. 18-32)."""

import numpy as np
import pytest

import aerotrim.rfa as rfa
from aerotrim.aero.gaf import GAF
from aerotrim.aero.theodorsen import jones, theodorsen
from aerotrim.errors import InputError


def _synthetic(n_r=3, n_c=4, roots=(-0.2, -0.9), seed=0):
    rng = np.random.default_rng(seed)
    n_a = len(roots)
    true = rfa.RationalFit(rng.normal(size=(n_r, n_c)), rng.normal(size=(n_r, n_c)),
                           rng.normal(size=(n_r, n_c)), rng.normal(size=(n_r, n_a)),
                           rng.normal(size=(n_a, n_c)), roots)
    k = np.linspace(0.0, 2.0, 25)
    return true, GAF(k, true.evaluate(k), 1.0)


def test_minimum_state_recovers_known_rational_function_to_1e8():
    """Data generated from Eq. 18 with 2 lag roots; the fit with root optimisation from the
    default roots recovers it (analytic target: zero error)."""
    true, gaf = _synthetic()
    fit = rfa.minimum_state(gaf, lags=2, optimise_roots=True)
    assert fit.relative_error < 1e-8
    assert np.allclose(np.sort(fit.R), np.sort(true.R), rtol=1e-6)
    k = np.linspace(0, 3, 7)
    assert np.allclose(fit.evaluate(k), true.evaluate(k), atol=1e-7)


def test_minimum_state_with_true_roots_is_exact_by_alternating_least_squares():
    true, gaf = _synthetic(seed=1)
    fit = rfa.minimum_state(gaf, roots=true.R)
    assert fit.relative_error < 1e-8
    assert fit.n_states == 2


def test_roger_recovers_roger_form_with_n_lags_times_n_cols_states():
    """Roger's Eq. 29 data with roots 0.2 and 0.9: linear least squares per term is exact."""
    rng = np.random.default_rng(2)
    n_r, n_c = 3, 4
    E = np.tile(np.eye(n_c), (2, 1))
    R = np.repeat([-0.2, -0.9], n_c)
    true = rfa.RationalFit(rng.normal(size=(n_r, n_c)), rng.normal(size=(n_r, n_c)),
                           rng.normal(size=(n_r, n_c)), rng.normal(size=(n_r, 2 * n_c)), E, R)
    k = np.linspace(0, 2, 20)
    fit = rfa.roger(GAF(k, true.evaluate(k), 1.0), roots=[0.2, 0.9])
    assert fit.relative_error < 1e-10
    assert fit.n_states == 2 * n_c


def _theodorsen_gaf():
    k = np.concatenate([[0.0], np.geomspace(0.01, 2.0, 40)])
    return GAF(k, theodorsen(k)[:, None, None], 1.0)


def test_two_lag_minimum_state_fit_of_theodorsen_beats_rt_jones():
    """REFERENCES.md section 1: R.T. Jones' C(k) approximation has max |error| ~ 0.0145 (k ~ 0.41).
    A 2-lag MS fit with C(0) = 1 kept exact and optimised roots must do better."""
    gaf = _theodorsen_gaf()
    k = gaf.k
    err_jones = np.abs(jones(k) - theodorsen(k)).max()
    assert err_jones == pytest.approx(0.0145, abs=5e-4)
    fit = rfa.minimum_state(gaf, lags=2, constraints=1, optimise_roots=True)
    err_ms = np.abs(fit.evaluate(k)[:, 0, 0] - theodorsen(k)).max()
    assert err_ms < err_jones
    assert fit.evaluate([0.0])[0, 0, 0] == pytest.approx(1.0, abs=1e-12)   # constraint exact
    assert fit.max_term_error == pytest.approx(err_ms, rel=1e-9)            # |C| peak is C(0) = 1


def test_root_optimisation_lowers_the_error_and_never_raises_it():
    gaf = _theodorsen_gaf()
    fit = rfa.minimum_state(gaf, lags=2, constraints=1, optimise_roots=True)
    h = fit.history
    assert h["weighted_error_optimised"] < 0.8 * h["weighted_error_start"]
    # started at a minimiser (exact data), the optimiser keeps the start
    true, g2 = _synthetic(seed=3)
    fit2 = rfa.minimum_state(g2, roots=true.R, optimise_roots=True)
    assert fit2.history["weighted_error_optimised"] <= fit2.history["weighted_error_start"]


def test_constraints_match_data_exactly_at_zero_and_at_kf():
    rng = np.random.default_rng(4)
    k = np.linspace(0, 1.5, 16)
    Q = theodorsen(k)[:, None, None] * rng.normal(size=(1, 2, 2)) + 0.3j * k[:, None, None]
    gaf = GAF(k, Q, 1.0)
    fit = rfa.minimum_state(gaf, lags=2, constraints=3, constraint_k=k[6])
    Qt = fit.evaluate(k)
    assert np.allclose(Qt[0], Q[0], atol=1e-12)
    assert np.allclose(Qt[6], Q[6], atol=1e-12)
    with pytest.raises(InputError):
        rfa.minimum_state(GAF(k[1:], Q[1:], 1.0), lags=2, constraints=1)


def test_alternating_iterations_lower_the_total_error_monotonically():
    """Seed 004 after Eq. 31: each D -> E -> D half-step is an exact least-squares solve."""
    from aerotrim.rfa.lsq import Problem, solve_right
    true, gaf = _synthetic(n_r=3, n_c=3, roots=(-0.1, -0.5, -1.4), seed=5)
    prob = Problem(gaf.k, gaf.Q)
    r = rfa.default_roots(gaf.k, 2)
    D = np.ones((3, 2))
    errs = []
    for _ in range(8):
        E, e1 = solve_right(prob, D, r)
        Dt, e2 = solve_right(prob.T, E.T, r)
        D = Dt.T
        errs += [e1, e2]
    assert all(b <= a * (1 + 1e-12) for a, b in zip(errs, errs[1:]))


def test_fit_file_holds_exactly_the_coefficients_of_eq18(tmp_path):
    true, gaf = _synthetic()
    fit = rfa.minimum_state(gaf, lags=2)
    fit.save(tmp_path / "fit.npz")
    with np.load(tmp_path / "fit.npz") as d:
        assert sorted(d.files) == ["A0", "A1", "A2", "D", "E", "R"]
        k = gaf.k
        p = 1j * k[:, None, None]
        lag = np.array([d["D"] @ np.linalg.solve(pk * np.eye(2) - np.diag(d["R"]), d["E"]) * pk
                        for pk in 1j * k])
        Q = d["A0"] + p * d["A1"] + p ** 2 * d["A2"] + lag
    assert np.allclose(Q, fit.evaluate(k))
    loaded = rfa.RationalFit.load(tmp_path / "fit.npz")
    assert np.allclose(loaded.evaluate(k), fit.evaluate(k))


def test_error_report_and_plot(tmp_path):
    gaf = _theodorsen_gaf()
    fit = rfa.minimum_state(gaf, lags=2)
    d = fit.to_dict()
    assert set(d) >= {"method", "n_states", "lag_roots", "relative_error", "max_term_error"}
    assert "largest term error" in str(fit)
    fit.plot(path=tmp_path / "term.png")
    assert (tmp_path / "term.png").stat().st_size > 0


def test_bad_inputs_raise_input_error():
    true, gaf = _synthetic()
    with pytest.raises(InputError):
        rfa.minimum_state(gaf, lags=0)
    with pytest.raises(InputError):
        rfa.minimum_state(gaf, lags=2, weighting="physical")
    with pytest.raises(InputError):
        rfa.minimum_state(gaf, lags=2, weighting="bogus")


def test_physical_weights_are_the_log_determinant_sensitivities_of_eq33():
    """Seed 004, Eq. 33: W_hh,l = q_d |C_s(ik_l)^-1|^T equals |d ln det C_s / d Q_ij| q_d (checked by
    central differences of ln det on the complex entries)."""
    from aerotrim.rfa.weighting import physical
    from aerotrim.structures.modal import ModalModel
    rng = np.random.default_rng(8)
    k = np.array([0.0, 0.2, 0.6])
    Q = rng.normal(size=(3, 2, 2)) + 1j * rng.normal(size=(3, 2, 2))
    gaf = GAF(k, Q, 0.5)
    modal = ModalModel(np.diag([1.0, 2.0]), np.diag([0.1, 0.1]), np.diag([50.0, 400.0]))
    V, rho = 20.0, 1.2
    W = physical(gaf, modal, V, rho, damping=0.0, floor=0.0)
    qd = 0.5 * rho * V ** 2
    l, i, j = 1, 0, 1
    s = 1j * k[l] * V / 0.5
    Cs = lambda Qm: modal.mass * s ** 2 + modal.damping * s + modal.stiffness - qd * Qm
    h = 1e-6
    E = np.zeros((2, 2))
    E[i, j] = h
    dlog = (np.log(np.linalg.det(Cs(Q[l] + E))) - np.log(np.linalg.det(Cs(Q[l] - E)))) / (2 * h)
    assert W[l, i, j] == pytest.approx(abs(dlog), rel=1e-6)


def test_control_and_gust_physical_weights_follow_eqs_35_and_37():
    """Seed 004: W_hc,l = q |T phi_sh C_s^-1|^T (T = I) and
    W_hg,l = (k^2 q V / b^2) |phi_zh C_s^-1| sqrt(Phi_w(k)) with the Dryden spectrum."""
    from aerotrim.rfa.weighting import physical
    from aerotrim.structures.modal import ModalModel
    rng = np.random.default_rng(9)
    k = np.array([0.0, 0.3, 0.9])
    Q = rng.normal(size=(3, 2, 4)) + 1j * rng.normal(size=(3, 2, 4))
    gaf = GAF(k, Q, 0.5, 0.0, {"structural": [0, 1], "control": [2], "gust": [3]})
    modal = ModalModel(np.diag([1.0, 2.0]), np.diag([0.1, 0.1]), np.diag([50.0, 400.0]))
    V, rho, L = 20.0, 1.2, 100.0
    S, phi = np.array([[0.3, 1.0]]), np.array([1.0, -0.5])
    W = physical(gaf, modal, V, rho, damping=0.0, floor=0.0, control_sensors=S, gust_sensor=phi,
                 gust_scale=L)
    qd, b = 0.5 * rho * V ** 2, 0.5
    for l in range(3):
        s = 1j * k[l] * V / b
        Ci = np.linalg.inv(modal.mass * s ** 2 + modal.damping * s + modal.stiffness - qd * Q[l][:, :2])
        assert np.allclose(W[l, :, 2], qd * np.abs(S @ Ci)[0])
        x = k[l] * V / b * L / V
        psd = L / (np.pi * V) * (1 + 3 * x ** 2) / (1 + x ** 2) ** 2
        assert np.allclose(W[l, :, 3], k[l] ** 2 * qd * V / b ** 2 * np.abs(phi @ Ci) * np.sqrt(psd))


def test_variable_projection_derivatives_match_finite_differences():
    """Golub & Pereyra (1973): the projected error ||(I - X X^+) Y||^2 of the minimum-state fit with
    E (and A0..A2) eliminated. Its Golub-Pereyra Jacobian equals CasADi's AD of the whole residual;
    the gradient 2 J'r and the Hessian agree with central differences; the error equals the
    weighted error of the E least-squares step (Eq. 31)."""
    import casadi as ca
    from aerotrim.rfa import varpro
    from aerotrim.rfa.lsq import Problem, solve_right
    rng = np.random.default_rng(11)
    k = np.linspace(0.0, 1.5, 12)
    Q = theodorsen(k)[:, None, None] * rng.normal(size=(1, 3, 2)) + 0.2j * k[:, None, None] ** 2
    prob = Problem(k, Q, rng.uniform(0.5, 2.0, Q.shape), constraints=2)
    n_a, n_r, n_c = 2, 3, 2
    f, fj, fjh = varpro._mapped(k.size, n_r, n_a, n_c)
    T, Y = varpro.projected_data(prob)
    th, D = np.log([0.15, 0.8]), rng.normal(size=(n_r, n_a))

    def cost(x):
        return float(f(x[:n_a], x[n_a:].reshape((n_r, n_a), order="F"), T, Y, k).full().sum())

    def grad(x):
        return fj(x[:n_a], x[n_a:].reshape((n_r, n_a), order="F"), T, Y, k)[1].full().sum(axis=1)

    x = np.concatenate([th, D.ravel(order="F")])
    assert cost(x) == pytest.approx(solve_right(prob, D, -np.exp(th))[1], rel=1e-10)
    ad = varpro.vp_functions_ad(k.size, n_r, n_a).map(n_c)(th, D, T, Y, k)
    gp = fjh(th, D, T, Y, k)
    for a, b in zip(ad, gp[:3]):
        assert np.allclose(a.full(), b.full(), rtol=1e-10, atol=1e-12 * np.abs(a.full()).max())
    h = 1e-6
    fd = np.array([(cost(x + h * e) - cost(x - h * e)) / (2 * h) for e in np.eye(x.size)])
    assert np.allclose(2 * grad(x), fd, rtol=1e-6, atol=1e-9 * np.abs(fd).max())
    H = gp[3].full().reshape(x.size, n_c, x.size).sum(axis=1)          # of ||r||^2 / 2
    fdH = np.array([(grad(x + h * e) - grad(x - h * e)) / (2 * h) for e in np.eye(x.size)])
    assert np.allclose(H, fdH, rtol=1e-5, atol=1e-6 * np.abs(fdH).max())


def test_variable_projection_reaches_at_least_the_joint_levenberg_marquardt_error():
    """The VP optimiser (default) against the earlier joint LM over roots, D and E: the same or a
    lower weighted error on a constrained 2-lag Theodorsen fit and a 3-lag synthetic Eq. 18 fit."""
    true, g2 = _synthetic(n_r=3, n_c=3, roots=(-0.1, -0.5, -1.4), seed=5)
    for gaf, kw in ((_theodorsen_gaf(), dict(lags=2, constraints=1)), (g2, dict(lags=3))):
        vp = rfa.minimum_state(gaf, optimise_roots=True, **kw).history
        lm = rfa.minimum_state(gaf, optimise_roots=True, root_optimiser="lm", **kw).history
        assert vp["weighted_error_optimised"] <= lm["weighted_error_optimised"] * (1 + 1e-9) + 1e-12
    with pytest.raises(InputError):
        rfa.minimum_state(g2, lags=2, optimise_roots=True, root_optimiser="bogus")


def test_default_constraints_keep_q0_on_every_column_with_gust_or_control_columns():
    """Issue 17: with a gust (or control) column the default fit keeps Q~(0) = Q(0) on every column
    (static aeroelastic stiffness and static gust force; Karpel's constraint, seed 004), also through
    the root optimisation; structural columns alone stay unconstrained."""
    rng = np.random.default_rng(12)
    k = np.concatenate([[0.0], np.geomspace(0.01, 2.0, 18)])
    C = theodorsen(k)[:, None, None]
    Q = C * rng.normal(size=(1, 2, 3)) + 0.3j * k[:, None, None] * rng.normal(size=(1, 2, 3))
    gaf = GAF(k, Q, 1.0, 0.0, {"structural": [0, 1], "gust": [2]})
    for opt in (False, True):
        fit = rfa.minimum_state(gaf, lags=2, optimise_roots=opt)
        assert fit.history["constraints"] == [1, 1, 1]
        assert np.all(fit.static_errors < 1e-10)
    plain = rfa.minimum_state(GAF(k, Q[:, :, :2], 1.0), lags=2)
    assert plain.history["constraints"] == [0, 0]
    assert rfa.minimum_state(gaf, lags=2, constraints=[0, 0, 1]).static_errors[2] < 1e-10
    assert rfa.roger(gaf, lags=2).history["constraints"] == [1, 1, 1]
    with pytest.raises(InputError):
        rfa.minimum_state(gaf, lags=2, constraints=[1, 1])
