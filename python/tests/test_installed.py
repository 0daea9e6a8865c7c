"""With AFFMETRICS_REQUIRE_INSTALLED=1 (CI), the package under test is the
installed wheel, not the source tree: python/affmetrics must not be what
was imported, and the compiled module is the one abi3 build that serves
every CPython from 3.9 on."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest

import affmetrics
from affmetrics import _affmetrics
from conftest import REPO

REQUIRED = os.environ.get("AFFMETRICS_REQUIRE_INSTALLED") == "1"


@pytest.mark.skipif(not REQUIRED, reason="AFFMETRICS_REQUIRE_INSTALLED=1 checks an installed wheel")
def test_the_installed_wheel_is_under_test():
    package = Path(affmetrics.__file__).resolve()
    assert not package.is_relative_to(REPO / "python"), package
    assert "site-packages" in package.parts
    # The compiled module of an abi3 wheel carries the stable-ABI suffix.
    assert Path(_affmetrics.__file__).name.endswith(".abi3.so"), _affmetrics.__file__


@pytest.mark.skipif(not REQUIRED, reason="AFFMETRICS_REQUIRE_INSTALLED=1 checks an installed wheel")
def test_no_rust_toolchain_on_path():
    # CI runs the tests of the installed wheel with cargo and rustc off PATH.
    assert shutil.which("cargo") is None and shutil.which("rustc") is None
