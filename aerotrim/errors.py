"""Exceptions raised by aerotrim.

Every error names the offending field, the value it had and what was expected, so a
command-line user sees one clear line (the CLI prints ``str(error)`` and exits with status 2
for :class:`InputError`).

Legal but odd input is reported with :func:`warn_input` (an :class:`InputWarning`; the CLI prints
it as one ``aerotrim: warning: ...`` line). A Ctrl-C is remembered by :func:`interrupt_guard` (and
the CLI's handler), so a solver that swallows ``KeyboardInterrupt`` (CasADi's Ipopt interface
turns it into ``NonIpopt_Exception_Thrown``) can be stopped by :func:`raise_if_interrupted`.
"""

import contextlib
import signal
import threading
import warnings


class AerotrimError(Exception):
    """Base class of every aerotrim error."""


class InputError(AerotrimError, ValueError):
    """Bad user input: a problem file, an argument or a condition that cannot be used."""

    def __init__(self, field, value, expected):
        self.field = field
        self.value = value
        self.expected = expected
        super().__init__(f"{field} = {value!r}: expected {expected}")


class UnknownNameError(InputError):
    """A table or key that its loader does not know (usually a typo).

    The message names the file, the table and the key, and suggests the closest valid name.
    """

    def __init__(self, where, name, valid, what="key"):
        import difflib
        self.where, self.name, self.valid, self.what = where, name, sorted(valid), what
        close = difflib.get_close_matches(str(name), [str(v) for v in valid], n=1, cutoff=0.5)
        hint = f"did you mean {close[0]!r}? " if close else ""
        shown = ", ".join(self.valid) if self.valid else "none"
        if len(shown) > 300:
            shown = shown[:300].rsplit(",", 1)[0] + ", ..."
        InputError.__init__(self, f"{where}: {name}", name, f"a known {what}")
        Exception.__init__(self, f"{where}: unknown {what} {name!r}: {hint}(known: {shown})")


class InputWarning(UserWarning):
    """Input that is legal but odd (the result may not be what was meant)."""


def warn_input(message):
    """Warn about legal but odd input in one line (an :class:`InputWarning`)."""
    warnings.warn(message, InputWarning, stacklevel=2)


# ---------------------------------------------------------------------- interrupts
_interrupt = {"flag": False}


def note_interrupt(signum=None, frame=None):
    """SIGINT handler: remember the interrupt, then raise ``KeyboardInterrupt`` as usual."""
    _interrupt["flag"] = True
    raise KeyboardInterrupt


def interrupt_requested():
    """True once a Ctrl-C has been seen by :func:`note_interrupt`."""
    return _interrupt["flag"]


def clear_interrupt():
    """Forget a remembered Ctrl-C (the CLI does this at the start of every command)."""
    _interrupt["flag"] = False


def raise_if_interrupted():
    """Raise ``KeyboardInterrupt`` if a Ctrl-C was seen (after a solver swallowed it)."""
    if _interrupt["flag"]:
        raise KeyboardInterrupt


@contextlib.contextmanager
def interrupt_guard():
    """Remember Ctrl-C during a block that calls a solver which may swallow it.

    In the main thread with Python's default SIGINT handler, the handler is replaced by
    :func:`note_interrupt` for the duration of the block; otherwise nothing changes. On leaving,
    :func:`raise_if_interrupted` turns a swallowed interrupt into ``KeyboardInterrupt``.
    """
    installed = False
    if threading.current_thread() is threading.main_thread():
        try:
            previous = signal.getsignal(signal.SIGINT)
            if previous is signal.default_int_handler:
                signal.signal(signal.SIGINT, note_interrupt)
                installed = True
                clear_interrupt()
        except (ValueError, TypeError):  # not supported here (embedded interpreter)
            installed = False
    try:
        yield
    finally:
        if installed:
            signal.signal(signal.SIGINT, previous)
    raise_if_interrupted()


class SolveError(AerotrimError, RuntimeError):
    """A numerical solve (trim, equilibrium, optimal control) did not converge.

    Attributes
    ----------
    status : str
        Ipopt's ``return_status`` string (or the solver's equivalent).
    diagnostics : list of str
        Human-readable lines: active bounds, the largest residuals and where they are.
    """

    def __init__(self, what, status, diagnostics=()):
        self.what = what
        self.status = status
        self.diagnostics = list(diagnostics)
        lines = [f"{what} failed: solver status {status}"]
        lines += [f"  {d}" for d in self.diagnostics]
        super().__init__("\n".join(lines))


class TrimError(SolveError):
    """A trim condition that cannot be met (active bound, infeasible equation)."""
