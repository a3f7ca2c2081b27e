"""MSC Nastran aeroelastic data in: QHH (QHG, QHJ) from OP4, the deck's MKAERO/AERO/FLUTTER cards from
the BDF, the modal model and the SOL 145 flutter summary from the F06, all through ``pyNastran``.

Conventions. Nastran's flutter equation ``[M p^2 + B p + K - q QHH(m, k)] u = 0`` uses the same sign as
:mod:`aerotrim.aero.gaf` (aerodynamic forces ``q QHH xi`` on the right-hand side) and the reduced
frequency ``k = omega (REFC / 2) / V``, so the GAF semichord is ``REFC / 2`` (m, or the deck's length
unit). Nastran writes one QHH block per (Mach, k) pair *per MKAERO1 card, then per Mach number of the
card, then per k of the card* (MKAERO2: pair by pair, in card order), cards in file order. The OP4 file
does not record the pairs; :func:`qhh_keys` rebuilds them from the deck, and :func:`read_qhh` returns
one :class:`~aerotrim.aero.gaf.GAF` per Mach number with the k values sorted.

What comes from where (``pyNastran``, optional dependency, extra ``nastran``):

* ``pyNastran.bdf.bdf.read_bdf``: AERO / AEROS (REFC, REFB, RHOREF), MKAERO1 / MKAERO2, FLUTTER with
  its FLFACT density ratios, Mach numbers and velocities, the case control (FMETHOD, SDAMP), TABDMP1
  and PARAM LMODES;
* ``pyNastran.op4.op4.read_op4``: the QHH (QHG, QHJ) blocks (a list of 2-D arrays, one per (Mach, k),
  or one 2-D matrix holding them side by side / stacked);
* ``pyNastran.f06.parse_flutter.make_flutter_response``: the SOL 145 flutter summary;
* ``pyNastran.op2.op2.read_op2``: real eigenvalues (LAMA) and MHH/KHH/BHH matrices where an OP2 has
  them (the pyNastran releases that install with numpy >= 2 cannot import their OP2 reader on
  numpy >= 2.4; :func:`read_op2_modal` says so).

pyNastran has no reader for the F06 real-eigenvalue table; :func:`read_f06_modes` reads that one
fixed-format table (mode, extraction order, eigenvalue, rad/s, Hz, generalised mass, stiffness).
"""

from __future__ import annotations

import contextlib
import io
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import InputError
from .gaf import GAF

__all__ = ["read_deck", "NastranDeck", "FlutterCase", "qhh_keys", "read_qhh", "qhh_blocks",
           "read_f06_modes", "read_op2_modal", "read_flutter_summary", "FlutterSummary",
           "nastran_damping_g"]

_MACH_TOL = 1e-6


def _pynastran(module, what):
    """Import a pyNastran module or raise an InputError naming the optional dependency."""
    import importlib
    try:
        return importlib.import_module(module)
    except ModuleNotFoundError as exc:
        if exc.name and exc.name.split(".")[0] == "pyNastran":
            raise InputError("pyNastran", "not installed",
                             f"the optional package pyNastran to read {what} "
                             "(pip install 'aerotrim[nastran]')") from None
        raise
    except ImportError as exc:      # e.g. pyNastran 1.3.x OP2 reader on numpy >= 2.4 (numpy.in1d)
        raise InputError("pyNastran", f"{module} cannot be imported ({exc})",
                         f"a pyNastran whose {what} reader works with numpy {np.__version__}") from None


def _quiet_log():
    try:
        from cpylog import SimpleLogger
        return SimpleLogger(level="error")
    except ModuleNotFoundError:   # pragma: no cover - cpylog comes with pyNastran
        return None


def _existing(path, what):
    p = Path(path)
    if not p.is_file():
        raise InputError(what, str(path), "an existing file")
    return p


# --------------------------------------------------------------------------------------- deck
@dataclass
class FlutterCase:
    """One SOL 145 subcase: its FLUTTER card and FLFACT values.

    Attributes
    ----------
    subcase : int
        Case-control subcase id (0 if the FMETHOD is global).
    sid, method : int, str
        FLUTTER card id and method (``"PK"``, ``"PKNL"``, ``"K"``, ...).
    densities : array
        Density ratios (multiply by RHOREF for kg/m^3 in SI decks).
    machs, velocities : array
        Mach numbers and velocities (deck units; negative entries of the card made positive).
    sdamp : int or None
        TABDMP1 id of the subcase's SDAMP, if any.
    """

    subcase: int
    sid: int
    method: str
    densities: np.ndarray
    machs: np.ndarray
    velocities: np.ndarray
    sdamp: int | None = None


@dataclass
class NastranDeck:
    """What a SOL 145 deck says about its aerodynamic tables and flutter cases.

    Attributes
    ----------
    path : str
    refc, refb, rhoref : float
        Reference chord and span (length unit of the deck) and density (mass/length^3) from AERO
        (REFC, RHOREF) and AEROS (REFC, REFB, RHOREF); ``refb`` is None with AERO only.
    mkaero : list of (machs, ks)
        Each MKAERO1 card as (its Mach numbers, its k values), MKAERO2 cards as pairs, file order.
    pairs : list of (mach, k)
        The (Mach, k) of each QHH block in the order Nastran writes them.
    flutter : list of FlutterCase
    damping_tables : dict int -> (f (Hz), g)
        TABDMP1 tables (type G or CRIT as given).
    damping_type : dict int -> str
    lmodes : int or None
        PARAM LMODES (number of modes in the dynamic analysis).
    """

    path: str
    refc: float
    refb: float | None
    rhoref: float
    mkaero: list
    pairs: list
    flutter: list = field(default_factory=list)
    damping_tables: dict = field(default_factory=dict)
    damping_type: dict = field(default_factory=dict)
    lmodes: int | None = None

    @property
    def semichord(self):
        """``REFC / 2``: the length that makes Nastran's k ``omega b / V``."""
        return 0.5 * self.refc

    @property
    def machs(self):
        """The distinct Mach numbers of the tables, ascending."""
        return sorted({round(m, 9) for m, _ in self.pairs})

    def case(self, mach=None, subcase=None):
        """The FlutterCase of a subcase id, or the first one at a Mach number (None if none)."""
        for c in self.flutter:
            if subcase is not None and c.subcase == subcase:
                return c
            if subcase is None and mach is not None and np.any(abs(c.machs - mach) < _MACH_TOL):
                return c
        return None


def qhh_keys(mkaero):
    """``(mach, k)`` of each QHH block in Nastran's write order.

    Parameters
    ----------
    mkaero : list
        ``("MKAERO1", machs, ks)`` (every Mach of the card with every k of the card: per Mach, then per
        k) or ``("MKAERO2", machs, ks)`` (pairwise) per card, in file order.
    """
    keys = []
    for kind, machs, ks in mkaero:
        if kind == "MKAERO2":
            keys += [(float(m), float(k)) for m, k in zip(machs, ks)]
        else:
            keys += [(float(m), float(k)) for m in machs for k in ks]
    return keys


def _flfact(model, sid, card, field_name):
    if sid in (None, 0):
        return np.zeros(0)
    if sid not in model.flfacts:
        raise InputError(f"FLUTTER {card} {field_name}", sid, "an FLFACT id defined in the deck")
    return np.asarray(model.flfacts[sid].factors, float)


def _subcase_param(sc, name):
    try:
        return sc.get_parameter(name)[0]
    except (KeyError, AttributeError):
        return None


def read_deck(path):
    """Read a SOL 145 bulk-data deck (with its INCLUDE files) through ``pyNastran``.

    Parameters
    ----------
    path : str
        The ``.bdf`` / ``.dat`` file.

    Returns
    -------
    NastranDeck
    """
    path = _existing(path, "Nastran deck")
    bdf = _pynastran("pyNastran.bdf.bdf", "BDF decks")
    with contextlib.redirect_stdout(io.StringIO()):
        model = bdf.read_bdf(str(path), xref=False, debug=None)
    aero, aeros = getattr(model, "aero", None), getattr(model, "aeros", None)
    if aeros is not None:
        refc, refb, rho = float(aeros.cref), float(aeros.bref), float(aeros.rho_ref)
    elif aero is not None:
        refc, refb, rho = float(aero.cref), None, float(aero.rho_ref)
    else:
        raise InputError(f"{path.name}: AERO/AEROS", None, "an AERO or AEROS card (REFC, RHOREF)")
    if aero is not None:             # SOL 145 uses AERO for the unsteady reference chord
        refc, rho = float(aero.cref), float(aero.rho_ref)
    if not refc > 0:
        raise InputError(f"{path.name}: REFC", refc, "a positive reference chord")
    cards = []
    for mk in model.mkaeros:
        kind = type(mk).__name__
        if kind == "MKAERO2":
            cards.append((kind, np.asarray(mk.machs, float), np.asarray(mk.reduced_freqs, float)))
        else:
            cards.append(("MKAERO1", np.asarray(mk.machs, float), np.asarray(mk.reduced_freqs, float)))
    if not cards:
        raise InputError(f"{path.name}: MKAERO1/MKAERO2", None, "at least one card (the GAF table)")
    fmethods = {}
    sdamps = {}
    cc = getattr(model, "case_control_deck", None)
    if cc is not None:
        for sid, sc in cc.subcases.items():
            fm = _subcase_param(sc, "FMETHOD")
            if fm is not None:
                fmethods[sid] = int(fm)
                sd = _subcase_param(sc, "SDAMP")
                sdamps[sid] = None if sd is None else int(sd)
    cases = []
    for sub, fid in sorted(fmethods.items()):
        if sub == 0 and len(fmethods) > 1:
            continue                  # global FMETHOD overridden in every subcase that has its own
        if fid not in model.flutters:
            raise InputError(f"subcase {sub} FMETHOD", fid, "a FLUTTER card id of the deck")
        f = model.flutters[fid]
        dens = _flfact(model, f.density, fid, "density")
        mach = _flfact(model, f.mach, fid, "mach")
        vel = np.abs(_flfact(model, f.reduced_freq_velocity, fid, "velocity"))
        cases.append(FlutterCase(sub, fid, str(f.method), dens, mach, vel, sdamps.get(sub)))
    tables, types = {}, {}
    for tid, t in getattr(model, "tables_sdamping", {}).items():
        tables[int(tid)] = (np.asarray(t.x, float), np.asarray(t.y, float))
        types[int(tid)] = str(getattr(t, "Type", "G"))
    lmodes = model.params["LMODES"].values[0] if "LMODES" in model.params else None
    return NastranDeck(str(path), refc, refb, rho, [(c[1].tolist(), c[2].tolist()) for c in cards],
                       qhh_keys(cards), cases, tables, types,
                       None if lmodes is None else int(lmodes))


# --------------------------------------------------------------------------------------- QHH
def _blocks_from_op4(item, n_blocks, name, path):
    """The (n_blocks, r, c) complex blocks of one OP4 matrix entry, however pyNastran returns it."""
    data = getattr(item, "data", None)
    if data is None:
        data = item[1] if isinstance(item, tuple) else item
    if isinstance(data, (list, tuple)):          # one 2-D array per block (what OUTPUT4 writes)
        arrays = [np.asarray(d.toarray() if hasattr(d, "toarray") else d, complex) for d in data]
        if any(a.ndim != 2 or a.shape != arrays[0].shape for a in arrays):
            raise InputError(f"{name} blocks in {path}", [a.shape for a in arrays[:3]],
                             "2-D matrices of one shape")
        if len(arrays) == n_blocks:
            return np.stack(arrays)
        if len(arrays) == 1:
            data = arrays[0]
        else:
            raise InputError(f"{name} blocks in {path}", len(arrays),
                             f"{n_blocks} blocks, one per (Mach, k) pair of the deck's MKAERO cards")
    Q = np.asarray(data.toarray() if hasattr(data, "toarray") else data, complex)
    if Q.ndim == 3 and Q.shape[0] == n_blocks:
        return Q
    return qhh_blocks(Q, n_blocks)


def qhh_blocks(matrix, n_k, n_mach=1, mach_index=0):
    """Split one 2-D matrix of side-by-side or stacked blocks into ``(n_k, r, c)`` blocks.

    Parameters
    ----------
    matrix : complex array (r, c n_k n_mach) or (r n_k n_mach, c) (square blocks: r = c)
    n_k : int
        Number of blocks per Mach number.
    n_mach, mach_index : int
        Number of consecutive Mach groups and the one to take (0-based).
    """
    Q = np.asarray(matrix.toarray() if hasattr(matrix, "toarray") else matrix, complex)
    if Q.ndim != 2:
        raise InputError("QHH matrix", Q.shape, "a 2-D matrix (or a list of blocks)")
    nb = n_k * n_mach
    if not 0 <= mach_index < n_mach:
        raise InputError("mach_index", mach_index, f"0..{n_mach - 1}")
    r, c = Q.shape
    if c == r * nb:
        blocks = Q.reshape(r, nb, r).transpose(1, 0, 2)
    elif r == c * nb:
        blocks = Q.reshape(nb, c, c)
    else:
        raise InputError("QHH shape", Q.shape,
                         f"(n_h, n_h x {nb}) or (n_h x {nb}, n_h) for {n_k} k values x {n_mach} Mach")
    return blocks[mach_index * n_k:(mach_index + 1) * n_k]


def read_qhh(path, deck=None, mach=None, name="QHH", k=None, semichord=None, mode_names=None,
             modes=None):
    """QHH (or QHG / QHJ: ``name``) from an OP4 file as GAFs, one per Mach number.

    Parameters
    ----------
    path : str
        OUTPUT4 file (ASCII or binary) written by the SOL 145 run.
    deck : str or NastranDeck, optional
        The run's deck: the (Mach, k) of every block come from its MKAERO1/MKAERO2 cards (file order;
        per card, per Mach, per k) and the semichord from AERO (``REFC / 2``). Without a deck, ``k``
        and ``semichord`` must be given and the file must hold a single Mach number's blocks in
        ascending k.
    mach : float, optional
        Return only the GAF at this Mach number (it must be tabulated).
    name : str
        Matrix name in the file.
    k : sequence of float, optional
        Without a deck: reduced frequencies of the blocks (``omega REFC / (2 V)``).
    semichord : float, optional
        Without a deck: ``REFC / 2`` (deck length unit).
    mode_names : list of str, optional
        Names of the rows/columns.
    modes : list of int, optional
        1-based mode numbers to keep (rows and columns of QHH; rows only for QHG/QHJ).

    Returns
    -------
    dict float -> GAF (``mach`` None) or GAF
        Structural partition: all columns for QHH, none for other matrices (``"control"`` is not
        assumed: QHG/QHJ columns are named ``col1...`` and put in an ``"input"`` partition).
    """
    op4 = _pynastran("pyNastran.op4.op4", "OP4 files")
    if deck is not None and not isinstance(deck, (str, Path, NastranDeck)):
        k, semichord, mach, deck = deck, mach, None, None     # legacy call read_qhh(path, k, semichord)
    if isinstance(deck, (str, Path)):
        deck = read_deck(deck)
    if deck is None:
        if k is None or semichord is None:
            raise InputError("read_qhh", "no deck", "the deck (for the MKAERO (Mach, k) pairs) or k= and semichord=")
        kk = np.asarray(k, float).ravel()
        pairs = [(0.0 if mach is None else float(mach), float(x)) for x in kk]
        b = float(semichord)
    else:
        pairs = list(deck.pairs)
        b = deck.semichord if semichord is None else float(semichord)
    path = _existing(path, "OP4 file")
    with contextlib.redirect_stdout(io.StringIO()):
        mats = op4.read_op4(str(path), matrix_names=[name])
    if name not in mats:
        raise InputError(f"OP4 file {path}", sorted(mats), f"a matrix named {name!r}")
    blocks = _blocks_from_op4(mats[name], len(pairs), name, path)
    if blocks.shape[0] != len(pairs):
        raise InputError(f"{name} blocks in {path}", blocks.shape[0],
                         f"{len(pairs)} blocks (one per MKAERO (Mach, k) pair)")
    n_r = blocks.shape[1]
    rows = list(range(n_r)) if modes is None else [int(m) - 1 for m in modes]
    if any(not 0 <= r < n_r for r in rows):
        raise InputError("modes", list(modes), f"mode numbers 1..{n_r}")
    square = name.upper().startswith("QHH")
    cols = rows if square else list(range(blocks.shape[2]))
    names = list(mode_names) if mode_names else [f"mode{r + 1}" for r in rows]
    if len(names) != len(rows):
        raise InputError("mode_names", names, f"{len(rows)} names")
    out = {}
    for m in sorted({round(p[0], 9) for p in pairs}):
        idx = [i for i, p in enumerate(pairs) if abs(p[0] - m) < _MACH_TOL]
        ks = np.array([pairs[i][1] for i in idx])
        order = np.argsort(ks, kind="stable")
        ks, idx = ks[order], [idx[i] for i in order]
        if np.any(np.diff(ks) <= 0):
            raise InputError(f"MKAERO k at Mach {m}", ks.tolist(), "distinct reduced frequencies")
        Q = blocks[idx][:, rows][:, :, cols]
        if square:
            out[m] = GAF(ks, Q, b, m, {"structural": list(range(len(rows)))}, names, names)
        else:
            cn = [f"col{j + 1}" for j in cols]
            out[m] = GAF(ks, Q, b, m, {"input": list(range(len(cols)))}, names, cn)
    if mach is None:
        return out
    for m, g in out.items():
        if abs(m - float(mach)) < _MACH_TOL:
            return g
    raise InputError("mach", mach, f"a tabulated Mach number: {sorted(out)}")


# --------------------------------------------------------------------------------------- modes
_EIG_ROW = re.compile(r"^\s*(\d+)\s+(\d+)\s+([-+0-9.E]+)\s+([-+0-9.E]+)\s+([-+0-9.E]+)\s+"
                      r"([-+0-9.E]+)\s+([-+0-9.E]+)\s*$")


def read_f06_modes(path):
    """The real-eigenvalue table of a SOL 145 F06: the modes used in the dynamic analysis.

    The table titled ``ACTUAL MODES USED IN THE DYNAMIC ANALYSIS`` is taken when present, else the
    last ``R E A L   E I G E N V A L U E S`` table (after residual-vector augmentation).

    Parameters
    ----------
    path : str

    Returns
    -------
    dict with arrays ``mode`` (int), ``eigenvalue`` ((rad/s)^2), ``omega`` (rad/s), ``frequency`` (Hz),
    ``mass`` and ``stiffness`` (generalised, deck units) and ``title`` (str).
    """
    path = _existing(path, "F06 file")
    lines = path.read_text(errors="replace").splitlines()
    tables = []
    i = 0
    while i < len(lines):
        if "R E A L   E I G E N V A L U E S" in lines[i]:
            title = lines[i + 1].strip() if i + 1 < len(lines) else ""
            rows, j = [], i + 1
            while j < len(lines) and j < i + 8 and not _EIG_ROW.match(lines[j]):
                j += 1
            while j < len(lines):
                m = _EIG_ROW.match(lines[j])
                if not m:
                    break
                rows.append([float(x) for x in m.groups()])
                j += 1
            if rows:
                tables.append((title, np.array(rows)))
            i = j
        else:
            i += 1
    if not tables:
        raise InputError(f"F06 file {path.name}", "no real eigenvalue table",
                         "a SOL 145 F06 with the R E A L   E I G E N V A L U E S table")
    used = [t for t in tables if "ACTUAL MODES USED" in t[0]]
    title, a = used[-1] if used else tables[-1]
    return {"mode": a[:, 0].astype(int), "eigenvalue": a[:, 2], "omega": a[:, 3],
            "frequency": a[:, 4], "mass": a[:, 5], "stiffness": a[:, 6], "title": title}


def read_op2_modal(path):
    """Real eigenvalues and MHH/KHH/BHH from an OP2 through ``pyNastran`` (where the OP2 has them).

    Returns
    -------
    dict with any of ``mass``, ``stiffness``, ``damping`` (n x n) and ``omega`` (rad/s); empty if the
    OP2 holds neither a real eigenvalue table nor those matrices.
    """
    path = _existing(path, "OP2 file")
    op2 = _pynastran("pyNastran.op2.op2", "OP2 files")
    with contextlib.redirect_stdout(io.StringIO()):
        model = op2.read_op2(str(path), debug=False, log=_quiet_log())
    out = {}
    mats = getattr(model, "matrices", {}) or {}
    for key, name in (("mass", "MHH"), ("stiffness", "KHH"), ("damping", "BHH")):
        if name in mats:
            m = mats[name]
            out[key] = np.asarray(getattr(m, "data", m).toarray() if hasattr(getattr(m, "data", m), "toarray")
                                  else getattr(m, "data", m), float)
    for eig in (getattr(model, "eigenvalues", {}) or {}).values():
        if hasattr(eig, "generalized_mass"):
            gm = np.asarray(eig.generalized_mass, float)
            gk = np.asarray(eig.generalized_stiffness, float)
            out.setdefault("mass", np.diag(gm))
            out.setdefault("stiffness", np.diag(gk))
            out["omega"] = np.asarray(eig.radians, float)
    return out


# --------------------------------------------------------------------------------------- summary
def nastran_damping_g(s, speed=None, refc=None):
    """Nastran's printed damping of roots ``s`` (1/s): ``g = 2 Re(s) / Im(s)`` for oscillatory roots,
    ``g = Re(s) REFC / (V ln 2)`` for real roots (Nastran's PK output for zero-frequency roots, which
    needs ``speed`` (m/s) and ``refc`` (m); NaN without them)."""
    s = np.asarray(s, complex)
    with np.errstate(invalid="ignore", divide="ignore"):
        osc = np.abs(s.imag) > 1e-9 * np.maximum(np.abs(s), 1e-300)
        g = np.where(osc, 2 * s.real / np.where(osc, np.abs(s.imag), 1.0), np.nan)
        if speed is not None and refc is not None:
            g = np.where(osc, g, s.real * refc / (np.asarray(speed, float) * np.log(2.0)))
    return g


@dataclass
class FlutterSummary:
    """The SOL 145 flutter summary of one subcase (one Mach number and density).

    Attributes
    ----------
    subcase : int
    mach, density_ratio : float
    method : str
    velocity : array (n_modes, n_V)
        Deck velocity unit (m/s in SI decks).
    damping : array (n_modes, n_V)
        Nastran's ``g = 2 Re(p)/Im(p)`` (for zero-frequency roots its decay measure, see
        :func:`nastran_damping_g`); positive unstable.
    frequency : array (n_modes, n_V)
        Hz.
    eigenvalue : complex array (n_modes, n_V)
        Nastran's complex eigenvalue ``p`` (1/s).
    """

    subcase: int
    mach: float
    density_ratio: float
    method: str
    velocity: np.ndarray
    damping: np.ndarray
    frequency: np.ndarray
    eigenvalue: np.ndarray

    def crossings(self, onset=1e-9):
        """Per point (mode, 1-based): the first interpolated crossing of ``g`` to above ``onset``.

        Returns
        -------
        list of dict ``mode``, ``speed`` (velocity unit), ``frequency`` (Hz), or ``speed`` None and
        ``unstable_from_start`` True/False when g does not cross inside the sweep.
        """
        out = []
        for j in range(self.damping.shape[0]):
            g, V, f = self.damping[j], self.velocity[j], self.frequency[j]
            rec = {"mode": j + 1, "speed": None, "frequency": None,
                   "unstable_from_start": bool(g[0] > onset)}
            for i in range(g.size - 1):
                if g[i] <= onset < g[i + 1] and f[i + 1] > 0:
                    t = (onset - g[i]) / (g[i + 1] - g[i])
                    rec.update(speed=float(V[i] + t * (V[i + 1] - V[i])),
                               frequency=float(f[i] + t * (f[i + 1] - f[i])))
                    break
            out.append(rec)
        return out


def read_flutter_summary(path):
    """The SOL 145 flutter summary tables of an F06, through ``pyNastran``'s F06 flutter parser.

    Parameters
    ----------
    path : str

    Returns
    -------
    list of FlutterSummary, one per subcase, in file order.
    """
    path = _existing(path, "F06 file")
    pf = _pynastran("pyNastran.f06.parse_flutter", "F06 flutter summaries")
    with contextlib.redirect_stdout(io.StringIO()):
        try:
            responses = pf.make_flutter_response(str(path), log=_quiet_log())
        except TypeError:            # older/newer signatures
            responses = pf.make_flutter_response(str(path))
    if isinstance(responses, tuple):
        responses = responses[0]
    out = []
    for sub, resp in responses.items():
        R = np.asarray(resp.results, float)
        names = list(getattr(resp, "names", []))
        col = lambda key, attr: getattr(resp, attr, names.index(key) if key in names else None)
        iv, ig, i_f = col("velocity", "ivelocity"), col("damping", "idamping"), col("freq", "ifreq")
        ir, ii = col("eigr", "ieigr"), col("eigi", "ieigi")
        out.append(FlutterSummary(int(sub), float(resp.mach), float(resp.density_ratio),
                                  str(resp.method), R[:, :, iv], R[:, :, ig], R[:, :, i_f],
                                  R[:, :, ir] + 1j * R[:, :, ii]))
    if not out:
        raise InputError(f"F06 file {path.name}", "no flutter summary", "a SOL 145 F06 with FLUTTER SUMMARY tables")
    return out
