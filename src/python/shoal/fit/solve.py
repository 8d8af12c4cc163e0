"""The fit: the robot model's parameters and each segment's start by robust least squares on
the tracks, the robot simulated in shoal's own physics (shoal.sim.Replay).

Unknowns: the fitted parameters, in units of their start values (so that every one is near 1),
and per segment the start state the tracker does not give (position, yaw, velocity, yaw rate;
depth and vertical speed unless the robot floats at the surface). Residuals: x and y of every
position sample, z of every depth sample (and yaw where tracked), each over its noise, Huber
weighted beyond HUBER_SIGMAS; and a weak prior on each start's yaw rate (YAW_RATE_PRIOR_RPS).

How: variable projection. For given parameters each segment's start is fitted on its own, a
small least-squares problem per segment, in parallel over the worker processes (a segment's
nearly free, strongly curved start directions, such as the yaw of a robot at rest, would hold
back every other unknown in one joint trust region). The parameters take Levenberg-Marquardt
steps on the Gauss-Newton matrix with every start eliminated (its Schur complement); the
derivatives are forward differences, segment by segment. The fit runs first on the tracks cut
into short windows (WINDOW_S, each with its own start: a wrong start model has not carried the
robot far within one), then on the full segments from the windows' parameters and starts, each
start's yaw and yaw rate chosen again among candidates; a segment fitted far worse than the
others (a start in a local minimum) is started again from its best candidates (rescue).

Uncertainty: the covariance of the parameters is S^-1, S that reduced Gauss-Newton matrix at
the optimum, each kind of measurement (positions, depths, yaws) scaled by its own residual
variance. A parameter is determined when (1) some sample depends on it and S is not singular
in it: the null space of the normalised S (eigenvalues below NULL_EIGENVALUE), taken back to
the relative parameters, has no component above NULL_COMPONENT on it, (2) no other parameter
is correlated with it beyond MAX_CORRELATION, and (3) its 95 % interval's half-width is at most
MAX_REL_HALF_WIDTH of its value (of FLOOR[path] when that is larger: the net buoyancy may be
near zero). A degenerate group ((1) or (2): mass, forces and drag scaled together) is reported
as it is; parameters failing (3) alone are held at their start values and the rest fitted again.
"""

import collections
import dataclasses
import math
import multiprocessing
import time

import numpy as np
import scipy.optimize

NULL_EIGENVALUE = 1e-7
NULL_COMPONENT = 0.1
UNEXCITED = 1e-9       # of the largest column: no sample depends on the parameter
MAX_CORRELATION = 0.99
MAX_REL_HALF_WIDTH = 0.25
FLOOR = {'robot.body.net_buoyancy_n': 1e-3}
Z95 = 1.959964
HUBER_SIGMAS = 3.0     # residuals beyond 3 sigma count linearly (outliers of the tracker)
REL_STEP = 1e-5        # finite-difference step, parameters (relative) and states (SI)
# How far each start-state component typically moves (least_squares' x_scale).
STATE_SCALE = np.array([0.01, 0.01, 0.01, 0.1, 0.01, 0.01, 0.01, 0.05])
# Each segment's start: at most INNER_NFEV evaluations, stopped when a step lowers its cost
# by less than INNER_FTOL of it.
INNER_NFEV = 30
INNER_FTOL = 1e-7
# The parameters' steps stop when one is predicted to lower the cost by less than PRED_TOL
# (the cost is half the sum of squared residuals in sigmas: a change of 1/2 is one sigma in
# one parameter).
PRED_TOL = 1e-2
# The start's yaw rate is all but free: under the quadratic yaw drag a fast turn at the start
# dies within a fraction of a second, and a start a little more or less turned does the same.
# A prior, 0 +- YAW_RATE_PRIOR_RPS (a Bluebot turns on the spot at about 0.3 rad/s), holds it.
YAW_RATE_PRIOR_RPS = 0.3
# The first stage: the tracks cut into windows of about WINDOW_S, each with its own start,
# where a wrong start model has not carried the robot far (the residuals are nearly linear in
# the unknowns), until a step is predicted to gain less than WINDOW_TOL. A weak prior keeps
# the parameters that short windows leave nearly free near their start values, +- WINDOW_PRIOR
# of themselves (a lab's robot is within some 40 % of the model).
WINDOW_S = 12.0
WINDOW_TOL = 5.0
WINDOW_PRIOR = 0.5
ALT_DRAG = 0.7          # the first stage's second start (_first_stage_starts)
WINDOW_TRIAL_STEPS = 2  # steps from each start before the best is taken on
WINDOW_NFEV = 8        # a window's start: at most this many evaluations per step
COMPARE_CLIP = 20.0     # see _compare
# A segment fitted with an RMS residual above RESCUE_RMS sigmas, and as many times the median
# segment's (a segment's RMS over some 600 residuals has a standard error near 0.03), is
# started again from its RESCUE_TRIALS best candidate starts.
RESCUE_RMS = 1.15
RESCUE_TRIALS = 3
RESCUE_ROUNDS = 3
Z_MARGIN_M = 0.1       # a start's LED1 at most this near the floor (the hull's height)
VERBOSE = 0            # each step on the parameters logged


@dataclasses.dataclass
class Noise:
    xy_m: float
    z_m: float
    yaw_rad: float


class Problem:
    """What one fit needs, shared with the worker processes (by fork)."""

    def __init__(self, scenario, profile, sets, paths, start, segments, windows, world_robot,
                 noise, tank, lower, upper):
        self.scenario, self.profile, self.sets = scenario, profile, list(sets)
        self.paths = list(paths)
        self.start = dict(start)
        self.scale = {p: max(abs(start[p]), FLOOR.get(p, 0.0)) or 1.0 for p in paths}
        self.segments = segments
        # The tracks as fitted: in segments ('full'), or in windows of about WINDOW_S, the first
        # of each segment where the segment starts ('windows').
        self.views = {'full': segments, 'windows': windows}
        self.first_window = {}
        for w in windows:
            for sg in segments:
                if sg.robot == w.robot and w.t0 == sg.t0:
                    self.first_window[sg.index] = w.index
        self.world_robot = world_robot     # {tracked robot: its robot in the scenario's world}
        self.noise = noise                 # {robot: Noise}
        self.tank = tank
        self.lower, self.upper = lower, upper   # {path: bound in SI} (+-inf: none)
        self.fixed = {}                    # path -> value, parameters held (not determined)

    def values(self, u, paths=None):
        """{path: SI value} of the free parameters in relative units u."""
        paths = self.paths if paths is None else paths
        return {p: float(ui) * self.scale[p] for p, ui in zip(paths, u)}

    def sets_for(self, values):
        return self.sets + ['%s=%r' % (p, float(v)) for p, v in values.items()]


# -- the worker side: simulations of segments under given parameters ------------------------

_P = None
_REPLAYS = collections.OrderedDict()


def _replay(key):
    r = _REPLAYS.get(key)
    if r is None:
        import shoal.sim
        values = dict(key)
        r = shoal.sim.Replay(_P.scenario, _P.profile, _P.sets_for(values), 0)
        _REPLAYS[key] = r
        while len(_REPLAYS) > 48:
            _REPLAYS.popitem(last=False)
    return r


def clamp_depth(state):
    """The start's depth held in the water: the surface (LED1 at z = 0) to near the floor."""
    s = np.array(state, float)
    s[2] = min(max(s[2], 0.0), _P.tank['depth_m'] - Z_MARGIN_M)
    return s


def simulate(key, seg, state):
    """(m, 8) states of `seg` at its sample times from `state`, under the model `key`."""
    r = _replay(key)
    s = clamp_depth(state)
    for _ in range(60):
        try:
            return r.run(_P.world_robot[seg.robot], s, seg.t0, seg.fin_t, seg.fins, seg.sample_t)
        except (RuntimeError, ValueError):
            s[:2] *= 0.98  # an optimiser's trial through the wall: a little toward the centre
    raise RuntimeError('segment %d: no start inside the tank near %s' % (seg.index, state))


def residuals(key, seg, state, out=None):
    if out is None:
        out = simulate(key, seg, state)
    n = _P.noise[seg.robot]
    rxy = ((out[seg.ixy, :2] - seg.xy) / n.xy_m).ravel()
    rz = (out[seg.iz, 2] - seg.z) / n.z_m
    dyaw = (out[seg.iyaw, 3] - seg.yaw + math.pi) % (2 * math.pi) - math.pi
    prior = [state[7] / YAW_RATE_PRIOR_RPS]
    return np.concatenate([rxy, rz, dyaw / n.yaw_rad, prior])


def _task(args):
    """Residuals of some segments under one model: [(segment, state)] -> [residuals]."""
    key, view, items = args
    return [residuals(key, _P.views[view][i], s) for i, s in items]


def huber_weights(r):
    return np.minimum(1.0, HUBER_SIGMAS / np.maximum(np.abs(r), 1e-300))


def huber_cost(r):
    a = np.abs(r)
    c = HUBER_SIGMAS
    return float(np.sum(np.where(a <= c, 0.5 * a * a, c * a - 0.5 * c * c)))


def _fit_state(key, seg, state, free, max_nfev):
    """The segment's start under a fixed model: its own small least-squares problem (its own
    trust region: one segment's turn does not hold back the others)."""
    s0 = np.array(state, float)

    def f(d):  # steps from s0: least_squares' first trust region is then of order x_scale
        s = s0.copy()
        s[free] += d
        return residuals(key, seg, s)
    res = scipy.optimize.least_squares(
        f, np.zeros(len(free)), x_scale=STATE_SCALE[free], loss='huber', f_scale=HUBER_SIGMAS,
        diff_step=REL_STEP, method='trf', max_nfev=max_nfev, ftol=INNER_FTOL, xtol=None,
        gtol=1e-10)
    s = s0.copy()
    s[free] += res.x
    return clamp_depth(s)


def _segment(args):
    """One segment under one model: its start fitted (max_nfev > 0), its residuals and, if
    asked, their derivatives by the free start components (N) and by the parameters (G, per
    unit of each parameter's scale)."""
    values, view, i, state, steps, max_nfev, want_jac = args
    key = _key(values)
    seg = _P.views[view][i]
    free = seg.free
    if max_nfev:
        state = _fit_state(key, seg, state, free, max_nfev)
    r = residuals(key, seg, state)
    if not want_jac:
        return state, r, None, None
    N = np.empty((len(r), len(free)))
    for c, k in enumerate(free):
        s = state.copy()
        s[k] += REL_STEP
        N[:, c] = (residuals(key, seg, s) - r) / REL_STEP
    G = np.empty((len(r), len(steps)))
    for j, (path, dvalue, du) in enumerate(steps):
        v = dict(values)
        v[path] += dvalue
        G[:, j] = (residuals(_key(v), seg, state) - r) / du
    return state, r, N, G


def _key(values):
    return tuple(sorted(values.items()))


# -- the driver ----------------------------------------------------------------------------------

class Pool:
    """Worker processes (fork: they inherit the problem), or this process alone for jobs = 1."""

    def __init__(self, problem, jobs):
        global _P
        _P = problem
        _REPLAYS.clear()
        self.jobs = jobs
        self.pool = multiprocessing.get_context('fork').Pool(jobs) if jobs > 1 else None

    def map(self, fn, tasks):
        if self.pool is None:
            return [fn(t) for t in tasks]
        return self.pool.map(fn, tasks, chunksize=1)

    def close(self):
        if self.pool is not None:
            self.pool.close()
            self.pool.join()


@dataclasses.dataclass
class Blocks:
    """Every segment at one point: its start, residuals, N and G (see _segment)."""
    states: list
    r: list
    N: list
    G: list

    @property
    def cost(self):
        return sum(huber_cost(r) for r in self.r)


@dataclasses.dataclass
class Fit:
    paths: list                # the parameters fitted in the final round
    values: dict               # path -> SI value (every requested path; held ones at start)
    ci95: dict                 # path -> (lo, hi) or None
    determined: dict           # path -> bool
    reasons: dict              # path -> why not determined
    correlation: np.ndarray    # among `paths`
    states: list               # per segment: its fitted start state
    states_before: list        # per segment: its start fitted under the start model
    residual_variance: dict    # per kind of measurement, after the noise estimated up front
    cost: float
    rounds: int
    iterations: int            # Gauss-Newton steps on the parameters, all rounds
    eigen: list                # the normalised reduced Gauss-Newton matrix's eigenvalues


class Solver:
    def __init__(self, problem, pool, log):
        self.P, self.pool, self.log = problem, pool, log
        self.iterations = 0

    def model_values(self, u, paths):
        v = dict(self.P.fixed)
        v.update(self.P.values(u, paths))
        return v

    def candidates(self, view, values, states, which, n=8):
        """{segment: [(cost, start)]}, best first: each start in `which` turned by each of n
        yaws, with its yaw rate as it is and at 0 (the tracker gives no yaw; a robot barely
        moving gives no heading, and a start caught turning the wrong way no turn rate)."""
        key = _key(values)
        trials = []
        for i in which:
            for k in range(n):
                for rate in (states[i][7], 0.0):
                    s = clamp_depth(states[i])
                    s[3] += 2 * math.pi * k / n
                    s[7] = rate
                    trials.append((i, s))
        out = self.pool.map(_task, [(key, view, trials[k::4 * self.pool.jobs])
                                    for k in range(min(len(trials), 4 * self.pool.jobs))])
        ranked = {i: [] for i in which}
        for k in range(min(len(trials), 4 * self.pool.jobs)):
            for (i, s), r in zip(trials[k::4 * self.pool.jobs], out[k]):
                ranked[i].append((huber_cost(r), s))
        for i in ranked:
            ranked[i].sort(key=lambda c: c[0])
        return ranked

    def pick_yaws(self, view, values, guesses):
        """Each segment's start with the best yaw (and yaw rate) of candidates()."""
        ranked = self.candidates(view, values, guesses, range(len(self.P.views[view])))
        return [ranked[i][0][1] for i in range(len(guesses))]

    def rescue(self, view, paths, u, B):
        """Segments fitted far worse than the others (a start caught in a local minimum: a
        wrong yaw, a turn the wrong way) started again from the best few candidates() under
        the fitted model; True when one got better (B is updated in place)."""
        rms = np.array([math.sqrt(np.mean(r[:-1] ** 2)) for r in B.r])
        bad = np.nonzero(rms > max(RESCUE_RMS, RESCUE_RMS * np.median(rms)))[0]
        if not len(bad):
            return False
        values = self.model_values(u, paths)
        ranked = self.candidates(view, values, B.states, bad)
        trials = [(i, s) for i in bad for _, s in ranked[i][:RESCUE_TRIALS]]
        out = self.pool.map(_segment, [(values, view, i, s, [], INNER_NFEV, False)
                                       for i, s in trials])
        better = []
        for (i, _), (s, r, _, _) in zip(trials, out):
            if huber_cost(r) < huber_cost(B.r[i]) - 1.0:
                B.states[i], B.r[i] = s, r
                better.append(int(i))
        self.log('shoal-fit: %d %s fitted far worse than the others (RMS %s sigma) '
                 'started again: %s' % (
                     len(bad), {'full': 'segment', 'windows': 'window'}[view] +
                     ('s' if len(bad) > 1 else ''), ', '.join('%.3g' % rms[i] for i in bad),
                     'better: %s' % ', '.join(map(str, sorted(set(better)))) if better
                     else 'no better'))
        return bool(better)

    def blocks(self, view, values, paths, states, max_nfev, want_jac):
        steps = []
        for p in paths:
            du = REL_STEP * max(1.0, abs(values[p] / self.P.scale[p]))
            if values[p] + du * self.P.scale[p] > self.P.upper[p]:
                du = -du
            steps.append((p, du * self.P.scale[p], du))
        tasks = [(values, view, i, states[i], steps, max_nfev, want_jac)
                 for i in range(len(self.P.views[view]))]
        out = self.pool.map(_segment, tasks)
        return Blocks(*map(list, zip(*out)))

    @staticmethod
    def reduced(B, p):
        """The Gauss-Newton system in the parameters with every segment's start eliminated
        (Schur complement), Huber-weighted: S (p x p), g (p), and per segment the terms that
        give its start's step for a parameter step."""
        S = np.zeros((p, p))
        g = np.zeros(p)
        parts = []
        for r, N, G in zip(B.r, B.N, B.G):
            w = np.sqrt(huber_weights(r))
            rw, Nw, Gw = w * r, w[:, None] * N, w[:, None] * G
            Mi = np.linalg.pinv(Nw.T @ Nw, rcond=1e-12, hermitian=True)
            A = Gw.T @ Nw
            S += Gw.T @ Gw - A @ Mi @ A.T
            g += Gw.T @ rw - A @ Mi @ (Nw.T @ rw)
            parts.append((Mi, Nw.T @ rw, A.T))
        return 0.5 * (S + S.T), g, parts

    def solve(self, view, paths, u, states, max_iter=40, max_nfev=INNER_NFEV, tol=PRED_TOL,
              prior_sd=None):
        """Levenberg-Marquardt on the parameters, every segment's start fitted again at each
        step (variable projection); with prior_sd, a prior on the parameters: their start
        values +- prior_sd of themselves. Returns (u, Blocks at u)."""
        p = len(paths)
        u0 = np.array([self.P.start[q] / self.P.scale[q] for q in paths])
        w0 = 0.0 if prior_sd is None else 1.0 / prior_sd ** 2

        def prior(u):
            return 0.5 * w0 * float(np.sum((u - u0) ** 2))
        values = self.model_values(u, paths)
        B = self.blocks(view, values, paths, states, max_nfev, True)
        cost = B.cost + prior(u)
        lam, nu = 1e-3, 2.0
        for _ in range(max_iter):
            if p == 0:
                break
            S, g, parts = self.reduced(B, p)
            S = S + w0 * np.eye(p)
            g = g + w0 * (u - u0)
            D = np.maximum(np.diag(S), 1e-12 * max(1.0, np.diag(S).max()))
            try:
                du = -np.linalg.solve(S + lam * np.diag(D), g)
            except np.linalg.LinAlgError:
                lam *= nu
                nu *= 2
                continue
            pred = -(g @ du + 0.5 * du @ S @ du)
            if not pred > tol:
                break
            u_new = u + du
            lo = np.array([self.P.lower[q] / self.P.scale[q] for q in paths])
            hi = np.array([self.P.upper[q] / self.P.scale[q] for q in paths])
            u_new = np.clip(u_new, lo, hi)
            # Each start refitted from where it was (its linear response to the step, -M^+ A^T
            # du, would step far along the starts' nearly flat, strongly curved directions).
            trial_states = B.states
            values_new = self.model_values(u_new, paths)
            B_new = self.blocks(view, values_new, paths, trial_states, max_nfev, True)
            cost_new = B_new.cost + prior(u_new)
            self.iterations += 1
            rho = (cost - cost_new) / pred
            if VERBOSE:
                self.log('  step: cost %.6g -> %.6g, predicted -%.4g, rho %.3g, lambda %.3g, '
                         '|du| %.3g' % (cost, cost_new, pred, rho, lam, np.abs(du).max()))
            if cost_new < cost:
                u, B, values = u_new, B_new, values_new
                done = cost - cost_new < tol
                cost = cost_new
                lam *= max(1.0 / 3.0, 1.0 - (2.0 * rho - 1.0) ** 3)
                nu = 2.0
                if done:
                    break
            else:
                lam *= nu
                nu *= 2.0
        return u, B

    def solve_rescued(self, view, paths, u, states, tries=RESCUE_ROUNDS, **kw):
        """solve(), then rescue() and solve() again while a rescue helps."""
        u, B = self.solve(view, paths, u, states, **kw)
        for _ in range(tries):
            if not self.rescue(view, paths, u, B):
                break
            u, B = self.solve(view, paths, u, B.states, **kw)
        return u, B

    def uncertainty(self, B, paths):
        """Covariance of the relative parameters, the residual variance, the correlations,
        which parameters lie in a singular direction, and the normalised eigenvalues."""
        p = len(paths)
        # The residual variance per kind of measurement (positions, depths, yaws): the noise
        # estimated from the data (segments.interpolation_noise) corrected by the fit's own
        # residuals, each kind's rows then scaled to unit variance.
        segs = self.P.views['full']
        kinds = [np.repeat([0, 1, 2, 3], [2 * len(sg.t_xy), len(sg.t_z), len(sg.t_yaw), 1])
                 for sg in segs]
        r = np.concatenate(B.r)
        k = np.concatenate(kinds)
        w = huber_weights(r)
        n_unknown = p + sum(N.shape[1] for N in B.N)
        dof = max(1, len(r) - n_unknown) / len(r)
        scale = np.ones(4)
        for c in (0, 1, 2):
            m = k == c
            if m.sum() > 10:
                scale[c] = math.sqrt(np.sum(w[m] * r[m] ** 2) / (m.sum() * dof))
        s2 = {name: float(scale[c] ** 2) for c, name in enumerate(('position', 'depth', 'yaw'))
              if (k == c).sum() > 10}
        f = [1.0 / scale[kk] for kk in kinds]
        Bs = Blocks(B.states, [r_ * f_ for r_, f_ in zip(B.r, f)],
                    [N * f_[:, None] for N, f_ in zip(B.N, f)],
                    [G * f_[:, None] for G, f_ in zip(B.G, f)])
        S, _, _ = self.reduced(Bs, p)
        d = np.sqrt(np.maximum(np.diag(S), 0.0))
        # A parameter no sample depends on (a fin never used) is left out of the analysis.
        excited = d > UNEXCITED * max(d.max(), 1e-300)
        ie = np.nonzero(excited)[0]
        de = d[ie]
        C = S[np.ix_(ie, ie)] / np.outer(de, de)
        lam, V = np.linalg.eigh(C)
        null = lam < NULL_EIGENVALUE * max(1.0, lam.max())
        inv = (V[:, ~null] / lam[~null]) @ V[:, ~null].T
        cov = np.full((p, p), np.nan)
        cov[np.ix_(ie, ie)] = inv / np.outer(de, de)
        # The singular directions in the relative parameters themselves (not normalised: the
        # scale of mass, forces and drag together moves each by the same fraction), and how
        # much of each parameter lies in them.
        singular = ~excited
        if null.any():
            Q, _ = np.linalg.qr(V[:, null] / de[:, None])
            singular[ie] = np.linalg.norm(Q, axis=1) > NULL_COMPONENT
        cov[np.ix_(singular, singular)] = np.nan
        sd = np.sqrt(np.maximum(np.diag(cov), 0.0))
        with np.errstate(invalid='ignore', divide='ignore'):
            corr = cov / np.outer(sd, sd)
        corr[~np.isfinite(corr)] = 0.0
        np.fill_diagonal(corr, 1.0)
        return cov, corr, s2, singular, ~excited, lam


def _judge(P, paths, values, sd, corr, singular, unexcited):
    """({path: why}, whether a group of them is degenerate) for the parameters the data do not
    determine (the module's rule)."""
    bad, degenerate = {}, False
    for j, p in enumerate(paths):
        if unexcited[j]:
            bad[p] = 'no sample depends on it: the tracks never excite it'
            continue
        if singular[j]:
            others = [q for k, q in enumerate(paths) if singular[k] and not unexcited[k] and k != j]
            bad[p] = ('the data leave it free: changing it together with %s leaves every '
                      'trajectory unchanged' % ', '.join(others) if others else
                      'the data leave it free: changing it leaves every trajectory unchanged')
            degenerate = True
            continue
        partners = [q for k, q in enumerate(paths)
                    if k != j and abs(corr[j, k]) > MAX_CORRELATION]
        if partners:
            bad[p] = 'correlated beyond %g with %s' % (MAX_CORRELATION, ', '.join(partners))
            degenerate = True
            continue
        half = Z95 * sd[j]
        ref = max(abs(values[p]), FLOOR.get(p, 0.0))
        if not half <= MAX_REL_HALF_WIDTH * ref:
            bad[p] = 'its 95 %% interval is +-%.3g, wider than %d %% of %.3g' % (
                half, round(100 * MAX_REL_HALF_WIDTH), ref)
    return bad, degenerate


def fit(problem, guesses, jobs, log=print, max_rounds=2):
    """Runs the fit; returns a Fit."""
    P = problem
    pool = Pool(P, jobs)
    try:
        sv = Solver(P, pool, log)
        paths = list(P.paths)
        u = np.array([P.start[p] / P.scale[p] for p in paths])
        # The first stage from each of its starts for a few steps (the basins part early),
        # then on from the best.
        tried = []
        for k, u1 in enumerate(_first_stage_starts(P, paths, u)):
            t1 = time.monotonic()
            values = sv.model_values(u1, paths)
            u1, B1 = sv.solve('windows', paths, u1, sv.pick_yaws('windows', values, guesses),
                              max_iter=WINDOW_TRIAL_STEPS, tol=WINDOW_TOL,
                              prior_sd=WINDOW_PRIOR, max_nfev=WINDOW_NFEV)
            log('shoal-fit: %d windows of about %g s, start %d: RMS %.3g sigma, %.1f s' % (
                len(P.views['windows']), WINDOW_S, k + 1, _rms(B1), time.monotonic() - t1))
            tried.append((B1.cost, k, u1, B1))
        _, k, u, B = min(tried, key=lambda c: _compare(c[3], tried[0][3]))
        t1 = time.monotonic()
        u, B = sv.solve_rescued('windows', paths, u, B.states, tol=WINDOW_TOL,
                                prior_sd=WINDOW_PRIOR, max_nfev=WINDOW_NFEV)
        log('shoal-fit: windows from start %d: RMS %.3g sigma, %.1f s' % (
            k + 1, _rms(B), time.monotonic() - t1))
        starts = [B.states[P.first_window[sg.index]] for sg in P.segments]
        # The yaws again, now on all of each segment: its first seconds may not tell them (a
        # robot coasting, or at rest).
        values = sv.model_values(u, paths)
        B = sv.blocks('full', values, [], sv.pick_yaws('full', values, starts), INNER_NFEV,
                      False)
        sv.rescue('full', paths, u, B)
        states = B.states
        held, reasons = {}, {}
        rounds = 0
        while True:
            rounds += 1
            t1 = time.monotonic()
            it0 = sv.iterations
            u, B = sv.solve_rescued('full', paths, u, states)
            states = B.states
            cov, corr, s2, singular, unexcited, lam = sv.uncertainty(B, paths)
            log('shoal-fit: round %d: %d parameters, RMS %.3g sigma, %d steps, %.1f s' % (
                rounds, len(paths), _rms(B), sv.iterations - it0, time.monotonic() - t1))
            values = P.values(u, paths)
            sd = np.sqrt(np.diag(cov)) * np.array([P.scale[p] for p in paths])
            bad, degenerate = _judge(P, paths, values, sd, corr, singular, unexcited)
            # A degenerate group (mass, forces and drag scaled together) has no value to hold
            # its members at: all of them are reported, none refitted. A parameter the data
            # barely touch is held at its start value and the rest fitted again.
            if not bad or degenerate or rounds >= max_rounds or len(bad) == len(paths):
                break
            for p in bad:
                held[p], reasons[p] = P.start[p], bad[p]
                P.fixed[p] = P.start[p]
            keep = [j for j, p in enumerate(paths) if p not in bad]
            paths = [paths[j] for j in keep]
            u = u[keep]
            log('shoal-fit: not determined, held at the start value, the rest fitted again: %s'
                % ', '.join(bad))
        for p, why in bad.items():
            held[p], reasons[p] = P.start[p], why
        if bad:
            # The starts again under the model as written (those just judged at their start
            # values), so that the report simulates the profile it writes.
            written = dict(P.fixed, **{q: v for q, v in values.items() if q not in bad})
            written.update({q: P.start[q] for q in bad})
            states = sv.blocks('full', written, [], states, INNER_NFEV, False).states
        # The start model at its best, for the report: each segment's start fitted under it.
        t2 = time.monotonic()
        before = sv.blocks('full', dict(P.start), [], states, 8, False).states
        log('shoal-fit: the starts under the start model (for the report): %.1f s' % (
            time.monotonic() - t2))
        out_values, ci, det = {}, {}, {}
        for p in P.paths:
            if p in held:
                out_values[p], ci[p], det[p] = P.start[p], None, False
            else:
                j = paths.index(p)
                v = values[p]
                out_values[p] = v
                ci[p] = (v - Z95 * sd[j], v + Z95 * sd[j])
                det[p] = True
        final = [p for p in paths if p not in bad]
        keep = [paths.index(p) for p in final]
        return Fit(paths=final, values=out_values, ci95=ci, determined=det, reasons=reasons,
                   correlation=corr[np.ix_(keep, keep)], states=states, states_before=before,
                   residual_variance=s2, cost=B.cost, rounds=rounds, iterations=sv.iterations,
                   eigen=[float(x) for x in lam])
    finally:
        pool.close()


def _first_stage_starts(P, paths, u):
    """The first stage's starting points: the start model, and, when the sway and yaw drag
    are both fitted, the start model with both at ALT_DRAG of their start values. In spot turns
    with no yaw measured the fit has two minima there: a robot drifting backward as its
    pectoral pushes (the start model's guess) or forward as the turn carries it; from a drag
    well above the true one the fit finds the first."""
    out = [u]
    drag = [j for j, p in enumerate(paths) if p in ('robot.drag.sway_cd', 'robot.drag.yaw_cd')]
    if len(drag) == 2:
        v = u.copy()
        v[drag] *= ALT_DRAG
        out.append(v)
    return out


def _compare(B, ref):
    """How much lower B's cost is than ref's, window by window, each window's difference held
    within +-COMPARE_CLIP: a window caught in a local minimum in one of them (a rescue's
    business) does not decide between two starts."""
    d = np.array([huber_cost(a) - huber_cost(b) for a, b in zip(B.r, ref.r)])
    return float(np.sum(np.clip(d, -COMPARE_CLIP, COMPARE_CLIP)))


def _rms(B):
    r = np.concatenate(B.r)
    return float(math.sqrt(np.mean(r * r)))


def predict(problem, values, states):
    """Each segment's simulated states (m, 8) under `values` from `states`."""
    global _P
    _P = problem
    key = _key(values)
    return [simulate(key, seg, s) for seg, s in zip(problem.segments, states)]
