"""The fixed default layout: the tank large on the left with the distances under it, every
follower's two cameras on the right, the other plots and the events in tabs."""
import rerun.blueprint as rrb


def blueprint(scene, speed=1.0):
    """speed: the time panel's playback speed (simulated s per second)."""
    followers = scene.followers()
    tank = rrb.Spatial3DView(name='Tank (z down)', origin='/tank',
                             eye_controls=rrb.EyeControls3D(position=(0.0, 0.0, -7.0),
                                                            look_target=(0.0, 0.0, 1.0),
                                                            eye_up=(1.0, 0.0, 0.0)))
    distances = rrb.Horizontal(
        rrb.TimeSeriesView(name='distance to the leader (m)', origin='/plots/dist_leader'),
        rrb.TimeSeriesView(name='distance to the slot (m)', origin='/plots/dist_slot'))
    tabs = [rrb.TextLogView(name='events', origin='/events'),
            rrb.TimeSeriesView(name='depth (m)', origin='/plots/depth'),
            rrb.TimeSeriesView(name='fins (Hz)', origin='/plots/fins')]
    for f in followers:
        base = '/plots/estimate/R%d' % f.id
        tabs.append(rrb.Horizontal(
            rrb.TimeSeriesView(name='R%d bearing (deg)' % f.id, origin=base + '/bearing_deg'),
            rrb.TimeSeriesView(name='R%d distance (m)' % f.id, origin=base + '/distance_m'),
            rrb.TimeSeriesView(name='R%d heading (deg)' % f.id, origin=base + '/heading_deg'),
            name='R%d vision vs truth' % f.id))
    left = rrb.Vertical(tank, distances, rrb.Tabs(*tabs), row_shares=[4, 1.5, 1.5])
    cams = [rrb.Spatial2DView(name='R%d %s' % (f.id, side), origin='/cams/R%d/%s' % (f.id, side))
            for f in followers for side in ('left', 'right')]
    time = rrb.TimePanel(timeline='sim', playback_speed=speed, state='collapsed')
    if not cams:
        return rrb.Blueprint(left, time, collapse_panels=True)
    right = rrb.Grid(*cams, grid_columns=2 if len(cams) <= 8 else 4)
    return rrb.Blueprint(rrb.Horizontal(left, right, column_shares=[3, 2]), time,
                         collapse_panels=True)
