"""FEM figure layout: fem_periods' period axis has integer ticks; in fig3_15 the upper panels' x labels do not
overlap the lower panels' titles."""
import numpy as np

import pipeline.figures.fem as FF


def _capture(monkeypatch):
    figs = []

    def save(fig, out, *args, **kw):
        figs.append(fig)
        return out

    monkeypatch.setattr(FF, "save_png", save)
    return figs


def test_period_axis_has_integer_ticks(monkeypatch, tmp_path):
    figs = _capture(monkeypatch)
    budget = [{"period": k, "storage_over_inflow": 0.1 / k, "clipped_over_inflow": 0.0, "outflow_over_inflow": 0.9,
               "ribbon_density_mean": 0.6, "peak_pressure_Pa": 8e6} for k in range(1, 6)]
    FF.plot_period_budget(tmp_path / "p.png", budget=budget)
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    FigureCanvasAgg(figs[0])
    figs[0].canvas.draw()
    ticks = [t for t in figs[0].axes[1].get_xticks() if 1 <= t <= 5]
    assert ticks and all(float(t).is_integer() for t in ticks)


def test_ribbon_map_labels_clear_the_lower_titles(monkeypatch, tmp_path):
    figs = _capture(monkeypatch)
    x, t = np.linspace(-0.02, 0.02, 11), np.linspace(0, 1, 20)
    FF.plot_ribbon_maps(tmp_path / "r.png", x=x, times=t, density_gap=np.full((20, 11), 0.6),
                        pressure_gap=np.full((20, 11), 1e7), x_A=-0.015, x_B=0.015, caption="a caption")
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    fig = figs[0]
    FigureCanvasAgg(fig)
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    upper, lower = fig.axes[0], fig.axes[2]
    label = upper.xaxis.label.get_window_extent(r)
    title = lower.title.get_window_extent(r)
    assert label.y0 > title.y1                           # display coordinates: y grows upwards


def _side_case(pattern: float):
    """A nip run of 3 periods whose ribbon has a side-to-side sinusoid of amplitude ``pattern`` (0: uniform), with 4
    noise-band replicates scattering by 0.002, and its side_to_side record from fem/side_to_side.py."""
    from fem.side_to_side import side_to_side
    T, n, x = 1.25, 24, np.linspace(-0.019, 0.019, 11)
    t = np.arange(1, 3 * n + 1) * T / n
    wave = pattern * np.sin(2 * np.pi * t / T)[:, None] * (x / 0.019)[None, :]
    dens = 0.6 + wave
    xA, xB = -0.014, 0.014
    last = slice(-n, None)
    a = np.array([np.interp(xA, x, r) for r in dens])[last]
    b = np.array([np.interp(xB, x, r) for r in dens])[last]
    rng = np.random.default_rng(3)
    ra = [a + 0.002 * rng.standard_normal() * np.sin(2 * np.pi * t[last] / T + rng.uniform(0, 6)) for _ in range(4)]
    rb = [b + 0.002 * rng.standard_normal() * np.sin(2 * np.pi * t[last] / T + rng.uniform(0, 6)) for _ in range(4)]
    band = {"times_s": t[last].tolist(), "replicates": 4, "density_A_replicates": ra, "density_B_replicates": rb,
            "pressure_A_replicates": [r * 5e7 for r in ra], "pressure_B_replicates": [r * 5e7 for r in rb]}
    side = {q: side_to_side(t[last], a * s, b * s, T, [r * s for r in ra], [r * s for r in rb])
            for q, s in (("density", 1.0), ("pressure", 5e7))}
    return dict(x=x, times=t, density_gap=dens, pressure_gap=dens * 5e7, x_A=xA, x_B=xB, band=band, side=side,
                period=T)


def test_fig3_15_difference_panel_follows_the_harmonic_test(monkeypatch, tmp_path):
    """The A − B column is drawn from the metrics' side_to_side record and its noise band, and its verdict is the
    harmonic test's: a known side-to-side pattern is resolved, a uniform ribbon is not."""
    for pattern, word in ((0.02, ": resolved"), (0.0, ": not resolved")):
        figs = _capture(monkeypatch)
        FF.plot_ribbon_maps(tmp_path / "r.png", **_side_case(pattern))
        ax = figs[0].axes
        titles = [a.get_title() for a in ax if a.get_title().startswith("A − B")]
        assert len(titles) == 2 and all(t.endswith(word) for t in titles), titles
        diff_ax = next(a for a in ax if a.get_title().startswith("A − B"))
        assert any("95 % band" in t.get_text() for t in diff_ax.get_legend().get_texts())
