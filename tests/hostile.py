"""Helpers of the hostile-input tests: a refusal must be prompt, and cases
whose old behaviour was to read without end (``/dev/zero``), to block (a
FIFO) or to take gigabytes run in a child process with a memory limit and a
timeout, so that a regression fails the test instead of the machine."""

from __future__ import annotations

import resource
import subprocess
import sys
import textwrap
import time

import pytest

#: "within a second": the bound every refusal here must meet.
PROMPT_S = 1.0
#: Address space of a child process: enough to import conica, far less than
#: an unbounded read would take.
CHILD_ADDRESS_SPACE = 3 << 30


def refused_promptly(error_type, call, *args):
    """The error ``call(*args)`` raises, checked to be ``error_type`` and prompt."""
    start = time.perf_counter()
    with pytest.raises(error_type) as e:
        call(*args)
    assert time.perf_counter() - start < PROMPT_S
    return e.value


def run_child(code: str, timeout: float = 20.0):
    """``(returncode, stdout, stderr, seconds)`` of ``python -c code`` with a
    bounded address space; a child that outlives ``timeout`` is killed."""
    def limit():
        resource.setrlimit(resource.RLIMIT_AS, (CHILD_ADDRESS_SPACE, CHILD_ADDRESS_SPACE))

    start = time.perf_counter()
    try:
        done = subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True, text=True,
                              timeout=timeout, preexec_fn=limit)
    except subprocess.TimeoutExpired:
        pytest.fail(f"the child process was still running after {timeout} s")
    return done.returncode, done.stdout, done.stderr, time.perf_counter() - start
