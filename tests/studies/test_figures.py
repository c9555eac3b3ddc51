"""``tactile-opt figures`` writes to ``results/`` (ignored by git) unless asked for ``paper/``,
and a store with one study never deletes the report sections of the others."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

from tactile_opt.cli import main
from tactile_opt.studies import report

ROOT = Path(__file__).resolve().parents[2]


def _git(repo: Path, *args: str) -> str:
    out = subprocess.run(["git", "-c", "user.name=t", "-c", "user.email=t@t", *args], cwd=repo,
                         capture_output=True, text=True, check=True)  # fmt: skip
    return out.stdout


@pytest.fixture
def repo(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A git repository holding a copy of the project's tracked ``paper/`` and ``.gitignore``,
    as the working directory."""
    if shutil.which("git") is None:
        pytest.skip("needs git")
    root = tmp_path / "repo"
    shutil.copytree(ROOT / "paper", root / "paper")
    shutil.copy(ROOT / ".gitignore", root / ".gitignore")
    _git(root, "init", "-q")
    _git(root, "add", "-A")
    _git(root, "commit", "-qm", "paper")
    monkeypatch.chdir(root)
    return root


def test_study_then_figures_leaves_the_tree_clean(repo: Path, capsys) -> None:
    argv = ["study", "fig5", "--trials", "1", "--max-touches", "8", "--executor", "serial", "-q"]
    assert main(argv) == 0
    assert main(["figures"]) == 0
    assert _git(repo, "status", "--porcelain") == ""
    written = repo / "results" / "figures"
    assert {"fig5_path_length.png", "fig5_touches.png", "results.md"} <= {
        p.name for p in written.iterdir()
    }
    assert "wrote results/figures/results.md" in capsys.readouterr().out

    # asked for, the paper's folder gets fig5's figures and section; the rest stays
    old = (repo / "paper" / "figures" / "results.md").read_text(encoding="utf-8")
    assert main(["figures", "--out", "paper"]) == 0
    changed = sorted(line[3:] for line in _git(repo, "status", "--porcelain").splitlines())
    assert changed == ["paper/figures/fig5_path_length.png", "paper/figures/fig5_touches.png",
                       "paper/figures/results.md"]  # fmt: skip
    new = (repo / "paper" / "figures" / "results.md").read_text(encoding="utf-8")
    before, after = report._sections(old), report._sections(new)
    assert list(after) == list(before)
    assert [t for t in before if before[t] != after[t]] == [report.SECTIONS["fig5"][0]]
