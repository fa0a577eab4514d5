"""Shared test fixtures: where the samples and the shared corpus live."""

from __future__ import annotations

import glob
import os

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SAMPLES = os.path.join(ROOT, "samples")
STUDIO = os.path.join(SAMPLES, "studio.mtl")
CORPUS = os.environ.get("MTLSTUDIO_CORPUS", os.path.join(os.path.dirname(ROOT), "shared", "corpus"))


def corpus_files(pattern: str = "**/*.mtl") -> list[str]:
    return sorted(glob.glob(os.path.join(CORPUS, pattern), recursive=True))


def corpus_params(pattern: str = "**/*.mtl"):
    """Parametrize over corpus files, or one skipped case when the corpus is absent."""
    files = corpus_files(pattern)
    if not files:
        return [pytest.param(None, marks=pytest.mark.skip(
            reason=f"shared corpus not found at {CORPUS} (a fresh clone has no ../shared/corpus)"))]
    return [pytest.param(f, id=os.path.relpath(f, CORPUS)) for f in files]


def corpus_file(relpath: str) -> str:
    path = os.path.join(CORPUS, relpath)
    if not os.path.exists(path):
        pytest.skip(f"shared corpus file {relpath} not found at {CORPUS}")
    return path


def dying_worker(opts, jobs, counter, chunk, queue):
    """A thumbnail worker process that takes one job and dies without a word (a driver crash),
    leaving the file named by $MTLSTUDIO_TEST_DIED behind to say it has taken its job."""
    with counter.get_lock():
        counter.value += 1
    open(os.environ["MTLSTUDIO_TEST_DIED"], "w").close()
    os._exit(3)
