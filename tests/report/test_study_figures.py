"""Study and optimiser outputs legible at 100 %: bounded figure width whatever the number of groups, the
contingency figure with the curtailed energy, human headers with units in the HTML tables."""

from __future__ import annotations

import matplotlib.image as mpimg
import numpy as np
import pandas as pd

from railnet.studies import contingency as cg
from railnet.studies.figures import bars_png


def test_many_grouped_bars_stay_ten_inches_wide(tmp_path):
    t = pd.DataFrame(np.arange(45.0).reshape(9, 5), columns=list("abcde"), index=[f"scenario {k}" for k in range(9)])
    h, w = mpimg.imread(bars_png(t, [(c, c) for c in "abcde"], tmp_path / "b.png", "energy [kWh]", "t")).shape[:2]
    assert 900 <= w <= 1150 and h >= 600  # drawn horizontally: as tall as the 45 bars need, not 2550 px wide
    h2, w2 = mpimg.imread(bars_png(t.iloc[:3], [("a", "a")], tmp_path / "s.png", "energy [kWh]")).shape[:2]
    assert 900 <= w2 <= 1150 and h2 < 600


def _contingency() -> pd.DataFrame:
    return pd.DataFrame({"outage": [cg.BASE, "SA", "SB"], "km": [np.nan, 0.0, 12.0],
                         "min_pantograph_voltage_v": [2600.0, 2500.0, 2300.0], "min_voltage_change_v": [0.0, -100.0,
                                                                                                         -300.0],
                         "time_below_umin1_s": [0.0, 0.0, 0.0], "u_mean_useful_v": [3400.0, 3300.0, 3200.0],
                         "curtailed_kwh": [1.0, 90.0, 220.0], "max_substation_peak_mw": [8.0, 9.0, 10.0],
                         "max_peak_substation": ["SB", "SB", "SC"], "max_delay_s": [0.0, 8.0, 28.0],
                         "trains_not_arrived": [0, 0, 0], "last_stop_delay_max_s": [0.0, 8.0, 28.0]})


def test_contingency_figure_and_table_show_the_curtailed_energy(tmp_path):
    df = _contingency()
    png = cg.figure_png(df, tmp_path / "c.png", 2000.0)
    assert mpimg.imread(png).shape[1] <= 1150
    html = cg.report_html(df, tmp_path / "c.html", "s.yaml", ["x"], png.name).read_text()
    assert "<th>traction curtailed [kWh]</th>" in html and "curtailed_kwh" not in html
    assert "<th>lowest pantograph voltage [V]</th>" in html
