"""The sweep file: loading with line-numbered, typed errors, and its expansion into runs.

A sweep file is a YAML mapping (see config/sweeps/ and the README). Errors read
`FILE:LINE: KEY: problem`, like the scenario loader's.
"""
import enum
import hashlib
import itertools
import json
import os
import re

import yaml
import yaml.constructor

from . import paths


class SweepError(Exception):
    """A sweep file that cannot be used; the message names the file, line and key."""


class Mode(enum.Enum):
    IN_PROCESS = 'in-process'
    LOCKSTEP = 'lockstep'


class Perception(enum.Enum):
    ANALYTIC = 'analytic'
    RENDERED = 'rendered'


class LogChoice(enum.Enum):
    NONE = 'none'    # the log is reduced to metrics, then deleted
    TRUTH = 'truth'  # every channel but the camera images
    ALL = 'all'


KEYS = ('name', 'scenarios', 'seeds', 'profiles', 'set', 'duration_s', 'mode', 'perception',
        'log', 'metrics_from_s', 'threshold_m')


class _Reader:
    """Typed access to the nodes of one YAML document, raising SweepError with a line."""

    def __init__(self, file):
        self.file = file
        self._constructor = yaml.constructor.SafeConstructor()

    def fail(self, node, key, problem):
        line = node.start_mark.line + 1 if node is not None else 1
        raise SweepError('%s:%d: %s: %s' % (self.file, line, key, problem))

    def value(self, node):
        return self._constructor.construct_object(node, deep=True)

    def scalar(self, node, key, types, type_name):
        if not isinstance(node, yaml.ScalarNode):
            self.fail(node, key, 'expected %s' % type_name)
        v = self.value(node)
        if float in types and isinstance(v, str) and node.style is None:
            # YAML 1.1 reads 1e3 as a string; the scenario loader (YAML 1.2) as a number.
            try:
                v = float(v)
            except ValueError:
                pass
        if isinstance(v, bool) and bool not in types:
            self.fail(node, key, "expected %s, got '%s'" % (type_name, node.value))
        if not isinstance(v, types):
            self.fail(node, key, "expected %s, got '%s'" % (type_name, node.value))
        return v

    def string(self, node, key):
        if isinstance(node, yaml.ScalarNode) and node.tag == 'tag:yaml.org,2002:str' \
                and node.value != '':
            return node.value
        self.fail(node, key, 'expected a string')

    def number(self, node, key, minimum=None, strictly=False):
        v = self.scalar(node, key, (int, float), 'a number')
        if minimum is not None and (v < minimum or (strictly and v == minimum)):
            self.fail(node, key, '%s must be %s %g' % (v, '>' if strictly else '>=', minimum))
        return float(v)

    def integer(self, node, key, minimum=None):
        v = self.scalar(node, key, (int,), 'an integer')
        if minimum is not None and v < minimum:
            self.fail(node, key, '%d must be >= %d' % (v, minimum))
        return v

    def choice(self, node, key, enum_type):
        names = [e.value for e in enum_type]
        if isinstance(node, yaml.ScalarNode):
            for e in enum_type:
                if node.value == e.value:
                    return e
        self.fail(node, key, "expected one of %s, got '%s'" % (
            ', '.join(names), getattr(node, 'value', '?')))

    def mapping(self, node, key):
        if not isinstance(node, yaml.MappingNode):
            self.fail(node, key, 'expected a mapping of keys to values')
        out = {}
        for k, v in node.value:
            name = self.string(k, key + '.?' if key else '?')
            if name in out:
                self.fail(k, self.join(key, name), 'duplicate key')
            out[name] = (k, v)
        return out

    def sequence(self, node, key, allow_scalar=False):
        if isinstance(node, yaml.SequenceNode):
            if not node.value:
                self.fail(node, key, 'expected a non-empty list')
            return list(node.value)
        if allow_scalar and isinstance(node, yaml.ScalarNode):
            return [node]
        self.fail(node, key, 'expected a list')

    @staticmethod
    def join(parent, key):
        return parent + '.' + key if parent else key


class Sweep:
    """A loaded sweep file."""

    def __init__(self):
        self.file = ''            # as given (errors name it so)
        self.name = ''
        self.scenarios = []       # absolute paths
        self.seeds = []
        self.profiles = ['default']
        self.sets = []            # [(path, [values...])], in file order
        self.lines = {}           # 'set.PATH[i]', 'scenarios[i]', 'profiles[i]' -> line
        self.duration_s = None    # None: each scenario's
        self.mode = Mode.IN_PROCESS
        self.perception = None    # None: each scenario's
        self.log = LogChoice.TRUTH
        self.metrics_from_s = 0.0
        self.threshold_m = None   # shoal-log metrics --threshold; None: its default


# Keys, list indices and `*` joined by dots, as --set takes them (shoal-sim checks the rest).
_SET_PATH = re.compile(r'^[A-Za-z_][A-Za-z0-9_]*(\.([A-Za-z0-9_]+|\*))*$')


def load_sweep(file):
    """Loads and checks a sweep file; raises SweepError."""
    try:
        with open(file, encoding='utf-8') as f:
            text = f.read()
    except OSError as e:
        raise SweepError('%s: cannot open file: %s' % (file, e.strerror))
    try:
        root = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.MarkedYAMLError as e:
        mark = e.problem_mark or e.context_mark
        line = mark.line + 1 if mark else 1
        raise SweepError('%s:%d: YAML syntax error: %s' % (file, line, e.problem or e.context))
    except yaml.YAMLError as e:
        raise SweepError('%s:1: YAML error: %s' % (file, e))
    r = _Reader(file)
    if not isinstance(root, yaml.MappingNode):
        raise SweepError('%s:1: the file must be a YAML mapping of keys to values' % file)
    top = r.mapping(root, '')
    for key, (knode, _) in top.items():
        if key not in KEYS:
            r.fail(knode, key, 'unknown key (known: %s)' % ', '.join(KEYS))
    for key in ('name', 'scenarios', 'seeds'):
        if key not in top:
            r.fail(root, key, "missing required key '%s'" % key)
    here = os.path.dirname(os.path.abspath(file))
    sw = Sweep()
    sw.file = file
    sw.name = r.string(top['name'][1], 'name')
    if not re.match(r'^[A-Za-z0-9_.-]+$', sw.name):
        r.fail(top['name'][1], 'name', 'only letters, digits, _ . - please')

    for i, n in enumerate(r.sequence(top['scenarios'][1], 'scenarios')):
        key = 'scenarios[%d]' % i
        p = r.string(n, key)
        full = p if os.path.isabs(p) else os.path.normpath(os.path.join(here, p))
        if not os.path.isfile(full):
            r.fail(n, key, "no such scenario file '%s' (relative paths are to the sweep file)"
                   % full)
        if full in sw.scenarios:
            r.fail(n, key, 'listed twice')
        sw.scenarios.append(full)
        sw.lines[key] = n.start_mark.line + 1

    sn = top['seeds'][1]
    if isinstance(sn, yaml.SequenceNode):
        sw.seeds = [r.integer(n, 'seeds[%d]' % i, 0) for i, n in enumerate(r.sequence(sn, 'seeds'))]
        if len(set(sw.seeds)) != len(sw.seeds):
            r.fail(sn, 'seeds', 'a seed is listed twice')
    elif isinstance(sn, yaml.MappingNode):
        m = r.mapping(sn, 'seeds')
        for k, (kn, _) in m.items():
            if k not in ('count', 'first'):
                r.fail(kn, 'seeds.' + k, 'unknown key (known: count, first)')
        if 'count' not in m:
            r.fail(sn, 'seeds.count', "missing required key 'count'")
        count = r.integer(m['count'][1], 'seeds.count', 1)
        first = r.integer(m['first'][1], 'seeds.first', 0) if 'first' in m else 0
        sw.seeds = list(range(first, first + count))
    else:
        r.fail(sn, 'seeds', 'expected {count: N, first: S} or a list of seeds')

    if 'profiles' in top:
        profiles_dir = os.path.join(paths.SOURCE_DIR, 'config', 'profiles')
        sw.profiles = []
        for i, n in enumerate(r.sequence(top['profiles'][1], 'profiles', allow_scalar=True)):
            key = 'profiles[%d]' % i
            p = r.string(n, key)
            if '/' in p or p.endswith('.yaml'):
                full = p if os.path.isabs(p) else os.path.normpath(os.path.join(here, p))
                if not os.path.isfile(full):
                    r.fail(n, key, "no such profile file '%s'" % full)
                p = full
            elif not os.path.isfile(os.path.join(profiles_dir, p + '.yaml')):
                known = sorted(f[:-5] for f in os.listdir(profiles_dir) if f.endswith('.yaml'))
                r.fail(n, key, "unknown profile '%s' (config/profiles/ has %s)" % (p, ', '.join(known)))
            if p in sw.profiles:
                r.fail(n, key, 'listed twice')
            sw.profiles.append(p)
            sw.lines[key] = n.start_mark.line + 1

    if 'set' in top:
        for path, (kn, vn) in r.mapping(top['set'][1], 'set').items():
            key = 'set.' + path
            if not _SET_PATH.match(path):
                r.fail(kn, key, 'not a scenario key path (e.g. followers.*.controller.slot.lateral_m)')
            values = []
            for i, n in enumerate(r.sequence(vn, key, allow_scalar=True)):
                if not isinstance(n, yaml.ScalarNode) or n.value == '' or n.tag.endswith(':null'):
                    r.fail(n, '%s[%d]' % (key, i), 'expected a number, a boolean or a string')
                v = r.value(n)
                if isinstance(v, str) and n.style is None:
                    try:
                        v = float(v)  # 1e-3: a number, as the scenario loader reads it
                    except ValueError:
                        pass
                if v in values:
                    r.fail(n, '%s[%d]' % (key, i), 'value listed twice')
                values.append(v)
                sw.lines['%s[%d]' % (key, i)] = n.start_mark.line + 1
            sw.sets.append((path, values))

    if 'duration_s' in top:
        sw.duration_s = r.number(top['duration_s'][1], 'duration_s', 0, strictly=True)
    if 'mode' in top:
        sw.mode = r.choice(top['mode'][1], 'mode', Mode)
    if 'perception' in top:
        sw.perception = r.choice(top['perception'][1], 'perception', Perception)
    if 'log' in top:
        sw.log = r.choice(top['log'][1], 'log', LogChoice)
    if 'metrics_from_s' in top:
        sw.metrics_from_s = r.number(top['metrics_from_s'][1], 'metrics_from_s', 0)
        if sw.duration_s is not None and sw.metrics_from_s >= sw.duration_s:
            r.fail(top['metrics_from_s'][1], 'metrics_from_s',
                   'must be less than duration_s (%g)' % sw.duration_s)
    if 'threshold_m' in top:
        sw.threshold_m = r.number(top['threshold_m'][1], 'threshold_m', 0, strictly=True)
    return sw


def format_value(v):
    """A swept value as shoal-sim's --set takes it and as the tables show it."""
    if isinstance(v, bool):
        return 'true' if v else 'false'
    if isinstance(v, float):
        return repr(v)
    return str(v)


def _short(path):
    """The readable part of a swept key in a run id: its last word."""
    return re.sub(r'\[.*?\]', '', path.split('.')[-1])


def _safe(s):
    return re.sub(r'[^A-Za-z0-9._-]+', '_', s)


def run_id(run):
    """Stable across expansions: readable fields and a hash of everything that shapes the
    results (not the log choice, nor paths)."""
    key = {
        'scenario': os.path.splitext(os.path.basename(run['scenario']))[0],
        'profile': run['profile'] if '/' not in run['profile'] else os.path.basename(run['profile']),
        'set': [[k, format_value(v)] for k, v in run['set'].items()],
        'seed': run['seed'], 'duration_s': run['duration_s'], 'mode': run['mode'],
        'perception': run['perception'], 'metrics_from_s': run['metrics_from_s'],
        'threshold_m': run['threshold_m'],
    }
    h = hashlib.sha1(json.dumps(key, sort_keys=True).encode()).hexdigest()[:8]
    parts = [key['scenario']]
    if run['profile'] != 'default':
        parts.append(os.path.splitext(key['profile'])[0])
    parts += ['%s%s' % (_short(k), format_value(v)) for k, v in run['set'].items()]
    parts.append('s%d' % run['seed'])
    return _safe('-'.join(parts)) + '-' + h


def expand(sw):
    """The runs of a sweep, in a fixed order: scenario, profile, set values, seed."""
    runs = []
    keys = [k for k, _ in sw.sets]
    combos = list(itertools.product(*[vals for _, vals in sw.sets])) if sw.sets else [()]
    for scen in sw.scenarios:
        for prof in sw.profiles:
            for combo in combos:
                for seed in sw.seeds:
                    run = {
                        'scenario': scen,
                        'scenario_name': os.path.splitext(os.path.basename(scen))[0],
                        'profile': prof,
                        'set': dict(zip(keys, combo)),
                        'seed': seed,
                        'duration_s': sw.duration_s,
                        'mode': sw.mode.value,
                        'perception': sw.perception.value if sw.perception else None,
                        'log': sw.log.value,
                        'metrics_from_s': sw.metrics_from_s,
                        'threshold_m': sw.threshold_m,
                    }
                    run['run_id'] = run_id(run)
                    runs.append(run)
    for i, run in enumerate(runs):
        run['index'] = i
    ids = [r['run_id'] for r in runs]
    assert len(set(ids)) == len(ids), 'run ids collide'
    return runs
