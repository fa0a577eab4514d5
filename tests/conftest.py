import os
import sys
import tempfile

sys.path.insert(0, os.path.dirname(__file__))
# prefiltered environments are cached on disk: the tests' cache is their own
os.environ.setdefault("MTLSTUDIO_CACHE_DIR", tempfile.mkdtemp(prefix="mtlstudio-test-cache-"))
# the editor's remembered lists (recent files, libraries reading outside): the tests' own
os.environ["XDG_CONFIG_HOME"] = tempfile.mkdtemp(prefix="mtlstudio-test-config-")


def pytest_addoption(parser):
    parser.addoption("--update-golden", action="store_true", default=False,
                     help="rewrite the golden images of tests/golden from the current renders")


import pytest  # noqa: E402


@pytest.fixture
def update_golden(request):
    return bool(request.config.getoption("--update-golden") or os.environ.get("MTLSTUDIO_UPDATE_GOLDEN"))
