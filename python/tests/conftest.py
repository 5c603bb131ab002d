"""Fixtures shared by the nnrobot tests: the repository's root and the `sim`
binary of the same workspace (to compare the package with the CLI)."""

import os
import shutil
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def repo_root() -> Path:
    """The workspace's root folder."""
    return REPO


@pytest.fixture(scope="session")
def sim_binary() -> Path:
    """The `sim` tool: $NNROBOT_SIM, else target/release/sim of this
    workspace, built with cargo if it is missing (skipped without cargo)."""
    env = os.environ.get("NNROBOT_SIM")
    if env:
        path = Path(env)
        if not path.is_file():
            pytest.fail(f"NNROBOT_SIM={env} is not a file")
        return path
    path = REPO / "target" / "release" / "sim"
    if not path.is_file():
        cargo = shutil.which("cargo")
        if cargo is None:
            pytest.skip("no sim binary (target/release/sim) and no cargo to build it")
        subprocess.run(
            [cargo, "build", "--release", "--locked", "-p", "sim-cli", "--bin", "sim"],
            cwd=REPO,
            check=True,
        )
    return path


def run_sim(sim: Path, *args: str, cwd: Path) -> subprocess.CompletedProcess:
    """Run `sim args...` in `cwd`; fail the test on a non-zero exit."""
    p = subprocess.run([str(sim), *args], cwd=cwd, capture_output=True, text=True)
    if p.returncode != 0:
        pytest.fail(f"sim {' '.join(args)} exited {p.returncode}: {p.stderr}")
    return p
