#include "shoal/bluebot.h"

#include "shoal/frames.h"

namespace shoal {

const char* fin_name(int fin) {
  switch (fin) {
    case kCaudal: return "caudal";
    case kPectoralLeft: return "pectoral_left";
    case kPectoralRight: return "pectoral_right";
    case kDorsal: return "dorsal";
    default: return "unknown";
  }
}

BluebotModel::BluebotModel() {
  fins[kCaudal] = {0.020, 3.0, 3.0, 1.4};
  fins[kPectoralLeft] = {0.006, 10.0, 10.0, 2.5};
  fins[kPectoralRight] = {0.006, 10.0, 10.0, 2.5};
  fins[kDorsal] = {0.020, 6.0, 6.0, 0.0};
  cameras[0].azimuth_rad = deg2rad(-80.0);
  cameras[1].azimuth_rad = deg2rad(80.0);
}

namespace {

void load_fin(ConfigNode n, FinParams* f) {
  n.get("max_force_n", &f->max_force_n, Range::positive());
  n.get("full_scale_hz", &f->full_scale_hz, Range::positive());
  n.get("max_hz", &f->max_hz, Range::positive());
  n.get("min_hz", &f->min_hz, Range::non_negative());
  if (f->min_hz > f->max_hz) n.fail("min_hz", "must not exceed max_hz");
  n.finish();
}

void load_vec3(ConfigNode& n, const char* key, Eigen::Vector3d* v, Range r = Range::any()) {
  double a[3] = {v->x(), v->y(), v->z()};
  n.get_vector(key, a, 3, r);
  *v = Eigen::Vector3d(a[0], a[1], a[2]);
}

}  // namespace

BluebotModel load_bluebot(ConfigNode n) {
  BluebotModel m;
  {
    ConfigNode b = n.child("body");
    b.get("body_length_m", &m.body_length_m, Range::positive());
    b.get("hull_length_m", &m.hull_length_m, Range::positive());
    b.get("hull_width_m", &m.hull_width_m, Range::positive());
    b.get("hull_height_m", &m.hull_height_m, Range::positive());
    load_vec3(b, "hull_center_m", &m.hull_center_m);
    b.get("effective_mass_kg", &m.effective_mass_kg, Range::positive());
    b.get("yaw_inertia_kgm2", &m.yaw_inertia_kgm2, Range::positive());
    b.get("net_buoyancy_n", &m.net_buoyancy_n, Range::closed(-1.0, 1.0));
    b.finish();
  }
  {
    ConfigNode d = n.child("drag");
    DragParams& p = m.drag;
    d.get("water_density_kgm3", &p.water_density_kgm3, Range::positive());
    d.get("surge_area_m2", &p.surge_area_m2, Range::positive());
    d.get("surge_cd_forward", &p.surge_cd_forward, Range::non_negative());
    d.get("surge_cd_backward", &p.surge_cd_backward, Range::non_negative());
    d.get("sway_area_m2", &p.sway_area_m2, Range::positive());
    d.get("sway_cd", &p.sway_cd, Range::non_negative());
    d.get("sway_cd_speed_gain", &p.sway_cd_speed_gain, Range::non_negative());
    d.get("heave_area_m2", &p.heave_area_m2, Range::positive());
    d.get("heave_cd", &p.heave_cd, Range::non_negative());
    d.get("yaw_area_m2", &p.yaw_area_m2, Range::positive());
    d.get("yaw_cd", &p.yaw_cd, Range::non_negative());
    d.get("yaw_cd_speed_gain", &p.yaw_cd_speed_gain, Range::non_negative());
    d.get("yaw_lever_m", &p.yaw_lever_m, Range::positive());
    d.get("reference_speed_mps", &p.reference_speed_mps, Range::positive());
    d.finish();
  }
  {
    ConfigNode f = n.child("fins");
    for (int i = 0; i < kNumFins; ++i) load_fin(f.child(fin_name(i)), &m.fins[i]);
    f.get_deg("pectoral_angle_deg", &m.pectoral_angle_rad, Range::closed(0.0, 90.0));
    f.get("pectoral_lever_arm_m", &m.pectoral_lever_arm_m, Range::positive());
    f.finish();
  }
  {
    ConfigNode l = n.child("leds");
    load_vec3(l, "led1_m", &m.leds_m[0]);
    load_vec3(l, "led2_m", &m.leds_m[1]);
    load_vec3(l, "led3_m", &m.leds_m[2]);
    l.finish();
  }
  {
    ConfigNode c = n.child("cameras");
    c.get_deg("left_azimuth_deg", &m.cameras[0].azimuth_rad, Range::closed(-180.0, 180.0));
    c.get_deg("right_azimuth_deg", &m.cameras[1].azimuth_rad, Range::closed(-180.0, 180.0));
    load_vec3(c, "left_position_m", &m.cameras[0].position_m);
    load_vec3(c, "right_position_m", &m.cameras[1].position_m);
    c.get("width_px", &m.lens.width_px, Range::closed(16, 4096));
    c.get("height_px", &m.lens.height_px, Range::closed(16, 4096));
    c.get_deg("fov_deg", &m.lens.fov_rad, Range{0.0, 220.0, true, false});
    c.get("perception_period_s", &m.perception_period_s, Range::positive());
    ConfigNode o = c.child("ocam");
    LensParams& p = m.lens;
    o.get("calib_width_px", &p.calib_width_px, Range::positive());
    o.get("calib_height_px", &p.calib_height_px, Range::positive());
    o.get("center_row_px", &p.center_row_px, Range::positive());
    o.get("center_col_px", &p.center_col_px, Range::positive());
    o.get("c", &p.c);
    o.get("d", &p.d);
    o.get("e", &p.e);
    o.get_vector("poly", p.poly.data(), 5);
    o.finish();
    c.finish();
  }
  n.finish();
  return m;
}

BluebotModel load_bluebot_file(const std::string& path) {
  return load_bluebot(ConfigNode::load_file(path));
}

}  // namespace shoal
