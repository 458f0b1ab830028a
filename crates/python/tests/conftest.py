"""Shared fixtures: the repository's root and the `kinopath` command line to compare against."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest

TESTS_DIR = Path(__file__).resolve().parent


def _find_repo_root() -> Path:
    """The Cargo workspace holding these tests: the nearest ancestor whose
    `Cargo.toml` declares `[workspace]` and that has `fixtures/` (the bindings'
    own `crates/python` may be a workspace of its own, so both are required)."""
    for candidate in TESTS_DIR.parents:
        manifest = candidate / "Cargo.toml"
        if (
            manifest.is_file()
            and (candidate / "fixtures").is_dir()
            and "[workspace]" in manifest.read_text(encoding="utf-8")
        ):
            return candidate
    # crates/python/tests -> crates/python -> crates -> the repository.
    return TESTS_DIR.parents[2]


@pytest.fixture(scope="session")
def repo_root() -> Path:
    return _find_repo_root()


@pytest.fixture(scope="session")
def cli(repo_root: Path) -> Path:
    """The `kinopath` binary: `$KINOPATH_CLI`, else `target/release/kinopath`, built if missing."""
    override = os.environ.get("KINOPATH_CLI")
    if override:
        path = Path(override)
        if not path.is_file():
            raise FileNotFoundError(f"KINOPATH_CLI={override} is not a file")
        return path
    exe = "kinopath.exe" if os.name == "nt" else "kinopath"
    path = repo_root / "target" / "release" / exe
    if not path.is_file():
        subprocess.run(
            ["cargo", "build", "--release", "--locked", "-p", "kinopath-cli"],
            cwd=repo_root,
            check=True,
        )
    if not path.is_file():
        raise FileNotFoundError(f"cargo build did not produce {path}")
    return path
