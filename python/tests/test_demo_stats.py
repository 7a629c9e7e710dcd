"""The demo's tracking figures are the core's error summary (``_core.error_stats``, the figures
``hapsuit eval arms`` gives): nearest-rank percentiles, RMS and maximum. Under 0.1 s."""

import numpy as np
import pytest

from hapsuit import _core
from hapsuit.commands.demo import _stats_mm


def test_tracking_figures_are_the_cores_error_summary():
    err_mm = [float((i * 8) % 21) for i in range(21)]  # 0..20 shuffled
    s = _stats_mm(np.array(err_mm) * 1e-3)
    assert s["samples"] == 21
    assert s["median_mm"] == pytest.approx(10.0) and s["p95_mm"] == pytest.approx(19.0)  # ranks round(q·20)
    assert s["max_mm"] == pytest.approx(20.0)
    assert s["rms_mm"] == pytest.approx(np.sqrt(np.mean(np.square(err_mm))))
    assert _core.error_stats(err_mm)["p95"] == 19.0
    assert _stats_mm(np.array([])) == {"samples": 0} and _core.error_stats([]) is None
