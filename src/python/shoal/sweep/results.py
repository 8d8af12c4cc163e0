"""DIR/results.csv and DIR/results.json: one row per run of the manifest, its swept values and
the numeric fields of its metrics.json, flattened (per follower: f<ID>.<field>,
f<ID>.vision.<field>)."""
import csv
import io
import json
import os

from .layout import read_json, read_status, run_dir, state_of, write_atomic
from .spec import format_value

RUN_FIELDS = ['run_id', 'scenario', 'seed', 'profile']


def _numeric(v):
    if isinstance(v, bool):
        return int(v)
    if isinstance(v, (int, float)):
        return v
    return None


def flatten(metrics):
    out = {}
    for k, v in metrics.items():
        n = _numeric(v)
        if n is not None and k != 'seed':
            out[k] = n
    collisions = 0
    for f in metrics.get('followers', []):
        for k, v in f.items():
            n = _numeric(v)
            if n is not None and k != 'id':
                out['f%d.%s' % (f['id'], k)] = n
        collisions += f.get('collisions', 0)
    for v in metrics.get('vision', []):
        for k, x in v.items():
            n = _numeric(x)
            if n is not None and k != 'id':
                out['f%d.vision.%s' % (v['id'], k)] = n
    out['collisions'] = collisions
    return out


def rows(out, runs):
    table = []
    for r in runs:
        st = read_status(out, r['run_id'])
        row = {'run_id': r['run_id'], 'scenario': r['scenario_name'], 'seed': r['seed'],
               'profile': r['profile']}
        for k, v in r['set'].items():
            row[k] = v
        row['state'] = state_of(st).value
        row['attempt'] = st.get('attempt') if st else None
        row['run_wall_s'] = st.get('wall_s') if st else None
        m = read_json(os.path.join(run_dir(out, r['run_id']), 'metrics.json'))
        if m and row['state'] == 'done':
            row.update(flatten(m))
        table.append(row)
    return table


def collect(out, runs):
    table = rows(out, runs)
    columns = []
    for row in table:
        for k in row:
            if k not in columns:
                columns.append(k)
    write_atomic(os.path.join(out, 'results.json'), json.dumps(table, indent=1) + '\n')
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator='\n')
    w.writerow(columns)
    for row in table:
        w.writerow(['' if row.get(c) is None else
                    (format_value(row[c]) if isinstance(row[c], (bool, float)) else row[c])
                    for c in columns])
    write_atomic(os.path.join(out, 'results.csv'), buf.getvalue())
    return table
