"""The marker of the MuJoCo tests (``tests/test_execute*.py``): ``needs_mujoco`` skips a
test when the ``mujoco`` package is missing, unless ``GRASPIDX_REQUIRE_MUJOCO`` (which
``.ci/run`` sets) or ``CI`` is set: then a missing ``mujoco`` fails at import."""

import os

import pytest

try:
    import mujoco  # noqa: F401
except ImportError:
    if os.environ.get("GRASPIDX_REQUIRE_MUJOCO") or os.environ.get("CI"):
        raise
    HAVE_MUJOCO = False
else:
    HAVE_MUJOCO = True

needs_mujoco = pytest.mark.skipif(not HAVE_MUJOCO, reason="needs mujoco: pip install mujoco")
