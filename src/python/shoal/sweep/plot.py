"""shoal-sweep plot: one panel per metric against a swept axis; each trial a point, each group's
median a line. Groups: the values of the other swept keys, profiles and scenarios."""
import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

CATEGORICAL = ('scenario', 'profile')


def plot(table, runs, path, metrics, x):
    swept = list(runs[0]['set'].keys()) if runs else []
    done = [row for row in table if row['state'] == 'done']
    if not done:
        raise ValueError('no finished run to plot yet')
    columns = sorted({k for row in done for k in row})
    if not metrics:
        metrics = sorted(k for k in columns if k.endswith('.dist_slot_mean_m')
                         and '.vision.' not in k)
    for m in metrics:
        if m not in columns:
            raise ValueError("no column '%s' in the results (some: %s)" % (
                m, ', '.join([k for k in columns if k.startswith('f')][:12])))
    x = x or (swept[0] if swept else 'scenario')
    if x not in columns:
        raise ValueError("no column '%s' to plot against (swept: %s)" % (
            x, ', '.join(swept + ['seed', 'scenario', 'profile'])))
    group_keys = [k for k in swept + list(CATEGORICAL) if k != x
                  and len({str(row.get(k)) for row in done}) > 1]
    xs = sorted({row[x] for row in done}, key=lambda v: (isinstance(v, str), v))
    numeric = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in xs)
    pos = {v: (float(v) if numeric else i) for i, v in enumerate(xs)}
    groups = sorted({tuple(str(row.get(k)) for k in group_keys) for row in done})
    fig, axes = plt.subplots(len(metrics), 1, figsize=(7, 2.8 * len(metrics)), squeeze=False)
    span = (max(pos.values()) - min(pos.values())) if len(pos) > 1 else 1.0
    for ax, m in zip(axes[:, 0], metrics):
        for gi, g in enumerate(groups):
            rows = [row for row in done if tuple(str(row.get(k)) for k in group_keys) == g
                    and row.get(m) is not None]
            if not rows:
                continue
            off = (gi - (len(groups) - 1) / 2) * 0.02 * span
            label = ', '.join('%s=%s' % (k.split('.')[-1], v)
                              for k, v in zip(group_keys, g)) or None
            px = np.array([pos[row[x]] + off for row in rows])
            py = np.array([row[m] for row in rows], dtype=float)
            pts = ax.plot(px, py, 'o', ms=3, alpha=0.45, label=label)[0]
            med_x = sorted({pos[row[x]] for row in rows})
            med_y = [np.median([row[m] for row in rows if pos[row[x]] == v]) for v in med_x]
            ax.plot(np.array(med_x) + off, med_y, '-s', color=pts.get_color(), ms=5)
        ax.set_ylabel(m)
        ax.grid(alpha=0.3)
        if not numeric:
            ax.set_xticks(list(pos.values()))
            ax.set_xticklabels([str(v) for v in xs], rotation=15)
        if len(groups) > 1 and ax is axes[0, 0]:
            ax.legend(fontsize=7)
    axes[-1, 0].set_xlabel(x + ' (points: trials; squares and lines: medians)')
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
