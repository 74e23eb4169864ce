"""FEM figure layout: fem_periods' period axis has integer ticks; in fig3_15 the upper panels' x labels do not
overlap the lower panels' titles."""
import numpy as np

import pipeline.figures.fem as FF


def _capture(monkeypatch):
    figs = []

    def save(fig, out):
        figs.append(fig)
        return out

    monkeypatch.setattr(FF, "_save", save)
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
