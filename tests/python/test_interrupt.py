"""Ctrl-C (SIGINT) interrupts a long call: KeyboardInterrupt, long before the call would end."""

import os
import signal
import subprocess
import sys
import time

import pytest

SCRIPT = r"""
import sys, time
import numpy as np
import skelnav
mode = sys.argv[1]
if mode == "labels":
    v = np.zeros((240, 240, 240), np.uint16)
    for i in range(60):
        v[4 * i:4 * i + 3, 4:236, 4:236] = i + 1      # 60 slabs, 160k voxels each
    call = lambda: skelnav.skeletonize_labels(v, threads=2)
else:
    m = np.zeros((200, 200, 200), bool)
    m[3:-3, 3:-3, 3:-3] = True                         # 7.5M voxels
    call = lambda: skelnav.skeletonize(m, threads=1)
print("start", flush=True)
t0 = time.perf_counter()
try:
    call()
    print("finished", time.perf_counter() - t0, flush=True)
except KeyboardInterrupt:
    print("interrupted", time.perf_counter() - t0, flush=True)
"""


@pytest.mark.parametrize("mode", ["labels", "single"])
def test_sigint_interrupts(mode):
    p = subprocess.Popen([sys.executable, "-c", SCRIPT, mode], stdout=subprocess.PIPE, text=True, env=os.environ)
    assert p.stdout.readline().strip() == "start"
    time.sleep(0.5)
    sent = time.perf_counter()
    p.send_signal(signal.SIGINT)
    out, _ = p.communicate(timeout=120)
    waited = time.perf_counter() - sent
    assert out.startswith("interrupted"), out
    print(mode, "interrupted", waited, "s after the signal")
    assert waited < 30, waited
