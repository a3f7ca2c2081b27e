import os

import pytest

os.environ.setdefault("MPLBACKEND", "Agg")
# One BLAS thread for the tests and the commands they start: the linear algebra here is small and
# dense, and multithreaded OpenBLAS spin-waits on a loaded machine (a 12 x 12 LU took ~5 ms instead of
# microseconds), which made the suite 5-10x slower under load without changing a result.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")
try:   # numpy may already be loaded by a plugin: limit its pools too
    from threadpoolctl import threadpool_limits
    threadpool_limits(1)
except ImportError:
    pass


@pytest.fixture(scope="session")
def navion():
    import aerotrim as at
    return at.load("navion")


@pytest.fixture(scope="session")
def navion_trim(navion):
    import aerotrim as at
    return at.trim(navion, at.LevelFlight(speed=53.64, altitude=0.0))


@pytest.fixture
def edited_problem(tmp_path):
    """``edited_problem(problem, old, new)``: the path of a copy of a built-in problem file with its
    first ``old`` replaced by ``new`` (in the test's folder); ``old`` must be in the file."""
    import aerotrim as at

    def edit(problem, old, new):
        text = open(at.problems.problem_path(problem)).read()
        assert old in text, f"{old!r} not in {problem}"
        path = tmp_path / "edited.toml"
        path.write_text(text.replace(old, new, 1))
        return path
    return edit


@pytest.fixture
def load_edited(edited_problem):
    """``load_edited(problem, old, new)``: ``at.load`` of :func:`edited_problem`'s file."""
    import aerotrim as at
    return lambda problem, old, new: at.load(str(edited_problem(problem, old, new)))
