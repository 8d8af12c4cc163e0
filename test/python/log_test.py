"""shoal.log: the tables hold what `shoal-log csv` writes for the same log, row for row and bit for
bit, also for logs that are cut short, corrupt, or hold foreign and malformed messages; missing
and non-LCM files raise naming the file."""
import csv
import os
import struct
import subprocess
import time
import warnings

import lcm
import numpy as np
import pytest
import yaml

import shoal.log
from shoal.depth_t import depth_t
from shoal.fin_cmd_t import fin_cmd_t
from shoal.truth_t import truth_t

BIN = os.environ.get('SHOAL_BIN_DIR', 'build/bin')
SRC = os.environ.get('SHOAL_SOURCE_DIR', '.')
SCENARIOS = os.path.join(SRC, 'config', 'scenarios')

# Two leaders and six followers: estimates with none, one and two leaders seen.
SCENARIO = '5_2_two_leaders'
SEED = 3

# The CSV files' columns, by table: (CSV column, table field).
KEY = [('utime', 'utime'), ('tick', 'tick'), ('id', 'robot')]
COLUMNS = {
    'truth': KEY + [(c, c) for c in ('x_m', 'y_m', 'z_m', 'yaw_rad', 'vx_mps', 'vy_mps',
                                     'vz_mps', 'yaw_rate_rps', 'leds_on')],
    'fins': KEY + [(c, c) for c in ('caudal_hz', 'pectoral_left_hz', 'pectoral_right_hz',
                                    'dorsal_hz')],
    'depth': KEY + [('depth_m', 'depth_m')],
    'estimates': KEY + [(c, c) for c in (
        'seen', 'num_blobs', 'rank', 'bearing_rad', 'pitch_rad', 'distance_m', 'heading_rad',
        'x_m', 'y_m', 'z_m', 'distance_valid', 'heading_valid')],
}


def sim(tmp, scenario, *args):
    path = os.path.join(tmp, scenario + '.lcmlog')
    subprocess.run([os.path.join(BIN, 'shoal-sim'), '--scenario',
                    os.path.join(SCENARIOS, scenario + '.yaml'), '--in-process', '--quiet',
                    '--log', path] + list(args), check=True, stdout=subprocess.DEVNULL)
    return path


def shoal_log_csv(path, expect_rc=0):
    """The CSV tables shoal-log writes for the log: {table: {column: numpy array}}."""
    out = path + '.csv'
    r = subprocess.run([os.path.join(BIN, 'shoal-log'), 'csv', path, '-o', out],
                       capture_output=True, text=True)
    assert r.returncode == expect_rc, r.stderr
    tables = {}
    for name in COLUMNS:
        with open(os.path.join(out, name + '.csv'), newline='') as f:
            rows = list(csv.reader(f))
        header, body = rows[0], rows[1:]
        assert header == [c for c, _ in COLUMNS[name]]
        tables[name] = {c: np.array([float(r[i]) if r[i] != '' else np.nan for r in body])
                        for i, c in enumerate(header)}
    return tables


def assert_same_as_csv(log, path, expect_rc=0):
    tables = shoal_log_csv(path, expect_rc)
    for name, columns in COLUMNS.items():
        table, expected = getattr(log, name), tables[name]
        assert len(table) == len(expected['utime']), name
        for column, field in columns:
            # Integers and flags exactly; the CSV's 17 digits give back each double exactly.
            np.testing.assert_array_equal(table[field].astype(np.float64), expected[column],
                                          err_msg='%s.%s' % (name, field))
        np.testing.assert_array_equal(table.time_s, table.utime / 1e6)


@pytest.fixture(scope='module')
def tmp(tmp_path_factory):
    return str(tmp_path_factory.mktemp('log'))


@pytest.fixture(scope='module')
def run(tmp):
    return sim(tmp, SCENARIO, '--perception', 'analytic', '--duration', '60',
               '--seed', str(SEED))


def copy_log(src, dst, edit=lambda i, channel, data: [(channel, data)]):
    """Writes src's events to dst through edit(index, channel, data) -> [(channel, data), ...]."""
    out, log = lcm.EventLog(dst, 'w', overwrite=True), lcm.EventLog(src)
    for i, ev in enumerate(log):
        for channel, data in edit(i, ev.channel, ev.data):
            out.write_event(ev.timestamp, channel, data)
    out.close()
    log.close()
    return dst


def test_tables_equal_shoal_log_csv(run):
    log = shoal.log.read(run)
    assert log.complete and not log.dropped
    assert_same_as_csv(log, run)
    # The log has every kind of estimates row: nothing seen, one leader, two.
    assert set(log.estimates.rank) == {-1, 0, 1}
    none = log.estimates[log.estimates.rank == -1]
    assert not none.seen.any() and np.isnan(none.distance_m).all()
    # A leader is parsed from its LED pair (and LED3), or from one lone blob (bearing only).
    seen = log.estimates[log.estimates.rank >= 0]
    assert set(seen.leader_num_blobs) <= {1, 2, 3}
    assert not seen.distance_valid[seen.leader_num_blobs == 1].any()


def test_run_info_and_one_truth_row_per_robot_and_tick(run):
    log = shoal.log.read(run)
    with open(os.path.join(SCENARIOS, SCENARIO + '.yaml')) as f:
        text = f.read()
    scenario = yaml.safe_load(text)
    assert log.info.scenario == SCENARIO
    assert log.info.seed == SEED
    assert log.info.mode == 'in-process' and log.info.perception == 'analytic'
    assert log.info.version and log.info.scenario_yaml == text
    n_robots = len(scenario['leaders']) + len(scenario['followers'])
    assert set(log.truth.robot) == set(range(n_robots))
    assert len(log.truth) == log.summary.ticks * n_robots
    assert log.summary.sim_time_s == pytest.approx(60.0, abs=0.1)
    assert log.channels[shoal.protocol.TRUTH] == log.summary.ticks


def test_images_only_when_asked(tmp):
    path = sim(tmp, '4_1_side_by_side', '--perception', 'rendered', '--duration', '4')
    assert shoal.log.read(path).images is None
    log = shoal.log.read(path, images=True)
    with open(os.path.join(SRC, 'config', 'bluebot.yaml')) as f:
        camera = yaml.safe_load(f)['cameras']
    # The follower (robot 1) takes a left and a right frame for each of its vision cycles.
    cycles = log.estimates.tick[log.estimates.robot == 1]
    img = log.images
    assert img.pixels.dtype == np.uint8
    assert img.pixels.shape == (2 * len(cycles), camera['height_px'], camera['width_px'])
    assert set(img.robot) == {1}
    np.testing.assert_array_equal(np.sort(img.tick[img.camera == 0]), np.sort(cycles))
    np.testing.assert_array_equal(np.sort(img.tick[img.camera == 1]), np.sort(cycles))
    assert img.pixels.max() > img.pixels.min()  # the leader's LEDs in a darker tank
    assert len(shoal.log.read(path, images=[0]).images) == 0
    assert_same_as_csv(log, path)


def test_fast_enough_for_a_long_run(tmp):
    path = sim(tmp, '5_2_hexagon', '--perception', 'analytic', '--duration', '500')
    t = time.process_time()
    log = shoal.log.read(path)
    cpu_s = time.process_time() - t
    assert len(log.truth) == 7 * log.summary.ticks
    assert cpu_s < 3.0, 'reading a 500 s hexagon took %.2f s of CPU' % cpu_s


def test_foreign_and_malformed_messages_are_counted_and_skipped(run, tmp):
    fins = fin_cmd_t()
    fins.robot_id, fins.caudal_hz = 9, 1.5
    negative = truth_t()
    negative.num_robots = -1

    def edit(i, channel, data):
        out = [(channel, data)]
        if i == 100:
            out += [('OTHER_THING', b'\x00' * 40),                      # foreign channel
                    (shoal.protocol.TRUTH, depth_t().encode()),          # another type
                    ('SHOAL_R1_FINS', fins.encode()[:-3]),               # short
                    ('SHOAL_R1_DEPTH', depth_t().encode() + b'\x00'),    # bytes left over
                    ('SHOAL_R2_LEADER', b'\xff' * 64),                   # garbage
                    (shoal.protocol.TICK, fins.encode()),                # another type
                    ('SHOAL_R3_CAM_LEFT', fins.encode()),                # another type
                    # What shoal-log takes as a fin command too: a _FINS channel, a fin_cmd_t.
                    ('OTHER_FINS', fins.encode())]
        if i == 200:
            out.append((shoal.protocol.TRUTH, negative.encode()))       # a negative count
        return out

    path = copy_log(run, os.path.join(tmp, 'foreign.lcmlog'), edit)
    log = shoal.log.read(path)
    assert log.complete
    assert log.dropped == {'OTHER_THING': 1, shoal.protocol.TRUTH: 2, 'SHOAL_R1_FINS': 1,
                           'SHOAL_R1_DEPTH': 1, 'SHOAL_R2_LEADER': 1, shoal.protocol.TICK: 1,
                           'SHOAL_R3_CAM_LEFT': 1}
    assert log.fins.robot[log.fins.caudal_hz == 1.5].tolist() == [9]
    clean = shoal.log.read(run)
    assert len(log.truth) == len(clean.truth) and len(log.depth) == len(clean.depth)
    # shoal-log itself fails on a truth_t with a negative count, so compare without it.
    path = copy_log(run, os.path.join(tmp, 'foreign2.lcmlog'),
                    lambda i, c, d: edit(i, c, d) if i != 200 else [(c, d)])
    assert_same_as_csv(shoal.log.read(path), path)


def events_end(path):
    """The byte offsets where the log's events end."""
    ends, off = [], 0
    with open(path, 'rb') as f:
        data = f.read()
    while off < len(data):
        _, _, _, c, d = struct.unpack_from('>IqqII', data, off)
        off += 28 + c + d
        ends.append(off)
    return data, ends


@pytest.mark.parametrize('where', ['inside an event', 'between events'])
def test_a_cut_log_gives_what_comes_before_the_cut(run, tmp, where):
    data, ends = events_end(run)
    cut = ends[500] + (10 if where == 'inside an event' else 0)
    path = os.path.join(tmp, 'cut.lcmlog')
    with open(path, 'wb') as f:
        f.write(data[:cut] + (b'' if where == 'inside an event' else b'\x01\x02'))
    with pytest.warns(shoal.log.CutLogWarning, match='cut.lcmlog.*byte offset %d' % ends[500]):
        log = shoal.log.read(path)
    assert log.error_offset == ends[500] and not log.complete
    assert sum(log.channels.values()) == 501
    assert_same_as_csv(log, path, expect_rc=3)


@pytest.mark.parametrize('junk_at', ['inside an event', 'between events'])
def test_a_corrupt_log_is_read_up_to_the_corruption(run, tmp, junk_at):
    data, ends = events_end(run)
    at = ends[300] + (40 if junk_at == 'inside an event' else 0)
    path = os.path.join(tmp, 'corrupt.lcmlog')
    with open(path, 'wb') as f:
        f.write(data[:at] + b'junk' * 3 + data[at:])
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter('always')
        log = shoal.log.read(path)
    assert [x.category for x in w] == [shoal.log.CutLogWarning]
    assert log.error_offset == (ends[301] if junk_at == 'inside an event' else ends[300])
    assert_same_as_csv(log, path, expect_rc=3)


def test_missing_and_non_lcm_files_raise_naming_the_file(tmp):
    missing = os.path.join(tmp, 'no-such.lcmlog')
    with pytest.raises(FileNotFoundError, match='no-such.lcmlog'):
        shoal.log.read(missing)
    with pytest.raises(IsADirectoryError, match=tmp):
        shoal.log.read(tmp)
    text = os.path.join(tmp, 'notes.txt')
    with open(text, 'w') as f:
        f.write('not a log at all\n' * 10)
    with pytest.raises(shoal.log.LogError, match='notes.txt: not an LCM log'):
        shoal.log.read(text)
    # The sync word, then nothing whole.
    stub = os.path.join(tmp, 'stub.lcmlog')
    with open(stub, 'wb') as f:
        f.write(struct.pack('>I', 0xEDA1DA01) + b'\x00' * 10)
    with pytest.raises(shoal.log.LogError, match='stub.lcmlog: not an LCM log: truncated'):
        shoal.log.read(stub)


def test_an_empty_log_gives_empty_tables(tmp):
    path = os.path.join(tmp, 'empty.lcmlog')
    open(path, 'wb').close()
    log = shoal.log.read(path)
    assert log.complete and log.info is None and log.summary is None
    for name in COLUMNS:
        assert len(getattr(log, name)) == 0
    assert_same_as_csv(log, path)
