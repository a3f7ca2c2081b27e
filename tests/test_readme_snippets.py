"""README.md keeps its promises: every ```python block runs alone, as written, and the set-up and
bad-input parts say what the tool does.

Each block runs in its own interpreter in an empty folder (so it needs its own imports and may
write its plots there). The slowest blocks (the manoeuvre and the nonlinear beam) take about half a
minute each.
"""

import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()
BLOCKS = re.findall(r"```python\n(.*?)```", README, re.S)


def _label(code):
    """A test id: the first line that is not an import or blank."""
    for line in code.splitlines():
        if line.strip() and not line.startswith(("import ", "from ")):
            return re.sub(r"\W+", "_", line.split("#")[0].strip())[:40].strip("_")
    return "block"


def test_readme_has_python_snippets():
    assert len(BLOCKS) >= 5


@pytest.mark.parametrize("code", BLOCKS, ids=[f"{i}-{_label(c)}" for i, c in enumerate(BLOCKS)])
def test_readme_snippet_runs_alone(code, tmp_path):
    r = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True,
                       timeout=600, env={**__import__("os").environ, "MPLBACKEND": "Agg"})
    assert r.returncode == 0, f"snippet failed:\n{code}\n--- stderr ---\n{r.stderr[-3000:]}"


def test_readme_states_the_bad_input_promise_with_exit_codes():
    assert "Bad input never passes silently" in README
    for status in ("| 0 |", "| 2 |", "| 130 |", "| 1 |"):
        assert status in README, status
    assert "--force" in README


def test_readme_lists_every_extra_and_documents_the_output_folder():
    try:
        import tomllib
    except ModuleNotFoundError:  # Python 3.10
        import tomli as tomllib
    extras = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["optional-dependencies"]
    for name in extras:
        assert f'pip install ".[{name}]"' in README, name
    assert "aerotrim-out/" in README and "`.gitignore`" in README
    assert "aerotrim-out/" in (ROOT / ".gitignore").read_text().split()
