#include "lcm_link.hpp"

#include <poll.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <thread>

#include "lander/param_upload_t.hpp"
#include "lander/plant_truth_t.hpp"

namespace harness {

namespace {
constexpr long kTruthEvery = 5;  ///< SIL_TRUTH every 5th step (10 Hz), at phase changes and at the end
constexpr double kRequestWait_s = 1.0;  ///< [s] wall: an image request still in flight behind its command
}  // namespace

// ---- Inbox ----

void Inbox::on_site(const lcm::ReceiveBuffer*, const std::string&, const lander::hazard_site_t* m) {
  if (listen_sites && m->request_id > 0 && !sites.count(m->request_id)) sites[m->request_id] = *m;
}
void Inbox::on_cmd(const lcm::ReceiveBuffer*, const std::string&, const lander::command_t* m) {
  if (m->step == want_step && !have_cmd) {
    cmd = *m;
    have_cmd = true;
  } else {
    ++stale_cmds;
  }
}
void Inbox::on_hk(const lcm::ReceiveBuffer*, const std::string&, const lander::housekeeping_t* m) {
  hk = *m;
  have_hk = true;
}
void Inbox::on_request(const lcm::ReceiveBuffer*, const std::string&, const lander::image_request_t* m) {
  requests[m->request_id] = *m;
}
void Inbox::on_ack(const lcm::ReceiveBuffer*, const std::string&, const lander::param_ack_t* m) {
  if (m->upload_seq == want_upload_seq) {
    ack = *m;
    have_ack = true;
  }
}

// ---- Bus ----

Bus::Bus(const std::string& url, const std::string& pub_url, const volatile std::sig_atomic_t* stop)
    : lc_(url), tx_(pub_url.empty() || pub_url == url ? nullptr : new lcm::LCM(pub_url)), stop_(stop) {
  if (!good()) return;
  lc_.subscribe("FSW_COMMAND", &Inbox::on_cmd, &in_);
  lc_.subscribe("FSW_HK", &Inbox::on_hk, &in_);
  lc_.subscribe("FSW_IMAGE_REQUEST", &Inbox::on_request, &in_);
  lc_.subscribe("FSW_PARAM_ACK", &Inbox::on_ack, &in_);
}

void Bus::listen_to_hazard() {
  in_.listen_sites = true;
  tx().subscribe("HAZARD_SITE", &Inbox::on_site, &in_);
  poll_tx_ = tx_ != nullptr;
}

/// One wait for messages on every network we listen to; <0 on an LCM error.
bool Bus::handle(int timeout_ms) {
  if (!poll_tx_) return lc_.handleTimeout(timeout_ms) >= 0;
  pollfd fds[2] = {{lc_.getFileno(), POLLIN, 0}, {tx_->getFileno(), POLLIN, 0}};
  const int n = poll(fds, 2, timeout_ms);
  if (n < 0) return errno == EINTR;
  if ((fds[0].revents & POLLIN) && lc_.handle() != 0) return false;
  if ((fds[1].revents & POLLIN) && tx_->handle() != 0) return false;
  return true;
}

bool Bus::wait_for(double timeout_s, double retry_s, const std::function<bool()>& done,
                   const std::function<void()>& resend, uint64_t* retries) {
  const auto t0 = Clock::now();
  double next_retry = retry_s;
  while (!done()) {
    if (*stop_) return false;
    const double el = since(t0);
    if (el > timeout_s) return false;
    if (el > next_retry) {
      resend();
      ++*retries;
      next_retry += retry_s;
    }
    const int ms = static_cast<int>(std::ceil(1000.0 * std::min(next_retry - el, timeout_s - el)));
    if (!handle(std::max(1, std::min(ms, 100))) && !*stop_) {
      std::fprintf(stderr, "sil: LCM receive failed\n");
      return false;
    }
  }
  return true;
}

// ---- LcmFsw ----

LcmFsw::LcmFsw(Bus& bus, const LcmOptions& o, const std::string& out_dir)
    : bus_(bus), o_(o), cmd_log_(out_dir + "/commands.csv"), rng_(sil::hash_keys(o.faults.seed, 0xFA017)) {
  // The command stream as the plant received and applied it (lossless, unlike a network logger):
  // what the determinism tests compare.
  cmd_log_ << "step,utime,seq,engine_on,thrust_N,dir_x,dir_y,dir_z,phase,safe,image_request_id\n";
}

bool LcmFsw::upload(const std::vector<FswParam>& params, std::string* why, int* rc) {
  lander::param_upload_t up{};
  up.utime = 0;
  up.seq = 1;
  up.count = static_cast<int16_t>(params.size());
  for (size_t i = 0; i < params.size(); ++i) {
    up.id[i] = static_cast<int16_t>(params[i].id);
    up.value[i] = params[i].value;
  }
  Inbox& in = bus_.in();
  in.want_upload_seq = up.seq;
  bus_.publish("SIL_FSW_PARAMS", up);
  const double timeout_s = 2.0 * o_.fsw_timeout_s;
  if (!bus_.wait_for(timeout_s, 0.2, [&] { return in.have_ack; }, [&] { bus_.publish("SIL_FSW_PARAMS", up); },
                     &upload_retries_)) {
    *rc = bus_.stopped() ? 5 : 4;
    *why = bus_.stopped() ? "interrupted before the landing started"
                          : "flight software silent: no parameter acknowledgement within " + std::to_string(timeout_s) +
                                " s (is build/bin/fsw running on the same URL?)";
    return false;
  }
  if (in.ack.status != 0) {
    *rc = 4;
    *why = "flight software refused the parameters: " + in.ack.message;
    return false;
  }
  fly0_ = Clock::now();
  return true;
}

void LcmFsw::pace(double t_s) {
  if (o_.speed <= 0.0) return;
  const double ahead = t_s / o_.speed - since(fly0_);
  if (ahead > 0) std::this_thread::sleep_for(std::chrono::duration<double>(ahead));
}

void LcmFsw::release_site(const SiteRelease& r, int64_t utime) {
  if (!r.any) return;
  if (r.bus_seq > 0) {  // the hazard process's answer, on the bus already
    seq_site_ = r.bus_seq;
    return;
  }
  if (!r.site.valid) return;
  lander::hazard_site_t hs{};
  hs.utime = utime;
  hs.seq = ++seq_site_;
  hs.request_id = static_cast<int32_t>(r.site.request_id);
  hs.status = 0;
  hs.safe = true;
  hs.east_m = r.site.east_m;
  hs.north_m = r.site.north_m;
  hs.score = 1.0;
  hs.method = 2;  // scripted stand-in (scenario [hazard]); the hazard process replaces it
  bus_.publish("HAZARD_SITE", hs);
}

// The raw measurements and the uplink into SIL_SENSORS (the flight app decodes them back unchanged).
static void fill_raw(const fsw_raw_sensors_t& r, const fsw_uplink_t& u, lander::sensors_t* s) {
  s->imu_t_s = r.imu_t_s;
  const double dv[3] = {r.imu_dv_b_mps.x, r.imu_dv_b_mps.y, r.imu_dv_b_mps.z};
  const double dth[3] = {r.imu_dtheta_b_rad.x, r.imu_dtheta_b_rad.y, r.imu_dtheta_b_rad.z};
  for (int i = 0; i < 3; ++i) {
    s->imu_dv_b_mps[i] = dv[i];
    s->imu_dtheta_b_rad[i] = dth[i];
  }
  s->imu_valid = r.imu_valid;
  s->star_t_s = r.star_t_s;
  s->star_q_mci_b[0] = r.star_q_mci_b.w;
  s->star_q_mci_b[1] = r.star_q_mci_b.x;
  s->star_q_mci_b[2] = r.star_q_mci_b.y;
  s->star_q_mci_b[3] = r.star_q_mci_b.z;
  s->star_valid = r.star_valid;
  s->range_t_s = r.range_t_s;
  for (unsigned i = 0; i < FSW_RANGE_BEAMS; ++i) {
    s->range_m[i] = r.range_m[i];
    s->range_valid[i] = r.range_valid[i];
  }
  s->vel_t_s = r.vel_t_s;
  for (unsigned i = 0; i < FSW_VEL_BEAMS; ++i) {
    s->vel_mps[i] = r.vel_mps[i];
    s->vel_valid[i] = r.vel_valid[i];
  }
  s->uplink_valid = u.valid;
  s->uplink_t_s = u.t_s;
  const double r0[3] = {u.r0_mci_m.x, u.r0_mci_m.y, u.r0_mci_m.z};
  const double v0[3] = {u.v0_mci_mps.x, u.v0_mci_mps.y, u.v0_mci_mps.z};
  for (int i = 0; i < 3; ++i) {
    s->uplink_r0_mci_m[i] = r0[i];
    s->uplink_v0_mci_mps[i] = v0[i];
  }
  for (int i = 0; i < 6; ++i) s->uplink_p0_diag[i] = u.p0_diag[i];
}

// SIL_SENSORS through the link faults (each publication, the first and every resend, draws anew).
void LcmFsw::publish_sensors(const lander::sensors_t& msg) {
  const LinkFaults& f = o_.faults;
  if (f.delay_p > 0 && rng_.uniform() < f.delay_p) {
    ++delays_;
    std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(f.delay_ms));
  }
  if (f.drop_p > 0 && rng_.uniform() < f.drop_p) {
    ++drops_;
    return;
  }
  bus_.publish("SIL_SENSORS", msg);
  if (f.dup_p > 0 && rng_.uniform() < f.dup_p) {
    ++dups_;
    bus_.publish("SIL_SENSORS", msg);
  }
}

void LcmFsw::log_command(const lander::command_t& c) {
  char row[320];
  std::snprintf(row, sizeof row, "%" PRId64 ",%" PRId64 ",%" PRId64 ",%d,%.17g,%.17g,%.17g,%.17g,%d,%d,%d\n", c.step,
                c.utime, c.seq, c.engine_on ? 1 : 0, c.thrust_N, c.dir_mci[0], c.dir_mci[1], c.dir_mci[2], c.phase,
                c.safe ? 1 : 0, c.image_request_id);
  cmd_log_ << row;
}

void LcmFsw::to_output(const lander::command_t& c, long k, StepOutput* o) {
  Inbox& in = bus_.in();
  o->cmd.engine_on = c.engine_on;
  o->cmd.thrust_N = c.thrust_N;
  o->cmd.dir_mci = sil::Vec3(c.dir_mci[0], c.dir_mci[1], c.dir_mci[2]);
  o->phase = c.phase;
  const bool hk_now = in.have_hk && in.hk.step == k;
  o->pitch_deg = hk_now ? in.hk.pitch_deg : NAN;
  o->tgo_s = hk_now ? in.hk.tgo_s : NAN;
  o->law = hk_now ? in.hk.law : -1;
  o->faults = hk_now ? static_cast<uint32_t>(in.hk.faults) : 0u;
  if (hk_now) {  // the estimate for the report: the same numbers as fsw_output_t in process
    const lander::housekeeping_t& h = in.hk;
    o->nav.valid = h.nav_running;
    o->nav.r_mci_m = sil::Vec3(h.nav_r_mci_m[0], h.nav_r_mci_m[1], h.nav_r_mci_m[2]);
    o->nav.v_mci_mps = sil::Vec3(h.nav_v_mci_mps[0], h.nav_v_mci_mps[1], h.nav_v_mci_mps[2]);
    o->nav.p_pos_m2 = sil::Vec3(h.nav_p_pos_m2[0], h.nav_p_pos_m2[1], h.nav_p_pos_m2[2]);
    o->nav.p_vel_m2ps2 = sil::Vec3(h.nav_p_vel_m2ps2[0], h.nav_p_vel_m2ps2[1], h.nav_p_vel_m2ps2[2]);
    o->nav.alt_m = h.alt_m;
  }
  if (c.image_request_id <= 0) return;
  const int32_t id = c.image_request_id;
  if (!in.requests.count(id)) {  // published before the command; give it a moment if still in flight
    bus_.wait_for(kRequestWait_s, 1e9, [&] { return in.requests.count(id) > 0; }, [] {}, &retries_);
  }
  if (!in.requests.count(id)) return;
  const lander::image_request_t& r = in.requests[id];
  o->request.request_id = static_cast<uint32_t>(r.request_id);
  o->request.kind = r.kind;
  o->request.centre_mci_m = sil::Vec3(r.center_mci_m[0], r.center_mci_m[1], r.center_mci_m[2]);
}

bool LcmFsw::step(const StepInput& in, StepOutput* out, std::string* why) {
  pace(in.t_s);
  last_step_ = in.k;
  const int64_t utime = std::llround(in.t_s * 1e6);
  release_site(in.site, utime);
  lander::sensors_t s{};
  s.utime = utime;
  s.seq = ++seq_sensors_;
  s.step = in.k;
  s.t_s = in.t_s;
  s.contact = in.contact;
  s.hazard_seq = seq_site_;
  fill_raw(in.raw, in.uplink, &s);
  Inbox& box = bus_.in();
  box.want_step = in.k;
  box.have_cmd = false;
  publish_sensors(s);
  if (!bus_.wait_for(o_.fsw_timeout_s, o_.retry_s, [&] { return box.have_cmd; }, [&] { publish_sensors(s); },
                     &retries_)) {
    char msg[200];
    if (bus_.stopped())
      std::snprintf(msg, sizeof msg, "interrupted at t = %f s", in.t_s);
    else
      std::snprintf(msg, sizeof msg, "flight software silent: no command for step %ld (t = %.2f s) within %.1f s",
                    in.k, in.t_s, o_.fsw_timeout_s);
    *why = msg;
    rc_ = bus_.stopped() ? 5 : 4;
    return false;
  }
  ++round_trips_;
  log_command(box.cmd);
  to_output(box.cmd, in.k, out);
  return true;
}

void LcmFsw::after_observe(long k, double t_s, int phase, const sil::Plant& plant, bool ending) {
  // 10 Hz (enough for plots, and a lighter load on listeners), and at every phase change and the
  // end, so a log alone gives the exact state at each phase boundary.
  if (k % kTruthEvery != 0 && !ending && phase == last_truth_phase_) return;
  last_truth_phase_ = phase;
  const auto& x = plant.state();
  lander::plant_truth_t tr{};
  tr.utime = std::llround(t_s * 1e6);
  tr.seq = ++seq_truth_;
  tr.step = k;
  for (int i = 0; i < 3; ++i) {
    tr.r_mci_m[i] = x.r_mci_m[i];
    tr.v_mci_mps[i] = x.v_mci_mps[i];
    tr.axis_mci[i] = x.axis_mci[i];
  }
  tr.mass_kg = x.mass_kg;
  tr.fuel_used_kg = x.fuel_used_kg;
  tr.engine_on = x.engine_on;
  tr.thrust_N = x.thrust_N;
  tr.alt_m = plant.altitude_m();
  // Relative to the rotating ground (docs/telemetry.md): the speeds of the velocity relative to the
  // surface (v - omega z x r), latitude/longitude and east/north of the Moon-fixed (MCMF) position.
  const sil::Vec3 upv = x.r_mci_m.normalized();
  const sil::Vec3 v_ground = plant.ground_velocity_mci_mps();
  tr.vz_mps = v_ground.dot(upv);
  tr.hspeed_mps = (v_ground - tr.vz_mps * upv).norm();
  const sil::Vec3 r_mcmf = plant.position_mcmf_m();
  double lat = 0, lon = 0;
  sil::latlon_from_vector(r_mcmf, &lat, &lon);
  tr.lat_deg = lat * 180.0 / M_PI;
  tr.lon_deg = lon * 180.0 / M_PI;
  const sil::SiteFrame& site = plant.terrain().frame();  // the plant's own site frame (MCMF axes)
  tr.east_m = r_mcmf.dot(site.east);
  tr.north_m = r_mcmf.dot(site.north);
  tr.touched_down = plant.touchdown().happened;
  bus_.publish("SIL_TRUTH", tr);
}

// ---- LcmHazardProcess ----

void LcmHazardProcess::on_request(const ImageRequest& r, double t_s, const sil::Plant& plant, sil::LandingMonitor*) {
  if (r.request_id == last_request_) return;
  last_request_ = r.request_id;
  pending_ = capture_for_request(camera_, sc_, r.request_id, r.kind, t_s, plant);
  std::string why;
  const int64_t utime = std::llround(t_s * 1e6);
  sent_ = sender_.send(pending_.map, plant.terrain().frame(), static_cast<int32_t>(r.request_id),
                       static_cast<int8_t>(r.kind), utime, bus_.stop_flag(), &why);
  if (!sent_) {
    ++failures_;
    std::fprintf(stderr, "sil: map %u not delivered: %s\n", r.request_id, why.c_str());
  }
}

SiteRelease LcmHazardProcess::due(double t, const sil::Plant& plant, sil::LandingMonitor* mon) {
  // Released at this step (deterministic in simulated time): wait for the answer if it is still
  // being computed; without it the flight software falls back itself.
  SiteRelease rel;
  if (!pending_.active || t < pending_.due_s) return rel;
  pending_.active = false;
  const int32_t id = static_cast<int32_t>(pending_.request_id);
  Inbox& in = bus_.in();
  if (sent_) bus_.wait_for(o_.hazard_timeout_s, 1e9, [&] { return in.sites.count(id) > 0; }, [] {}, &waits_);
  if (!in.sites.count(id)) {
    if (sent_) {  // (a map not delivered was counted when sending failed)
      ++failures_;
      std::fprintf(stderr, "sil: no hazard answer for map %d within %.1f s: the flight software will fall back\n", id,
                   o_.hazard_timeout_s);
    }
    return rel;
  }
  const lander::hazard_site_t& hs = in.sites[id];
  rel.any = true;
  rel.bus_seq = hs.seq;
  if (hs.status == 0 && hs.safe) mon->set_site(site_point_of(pending_.map, plant.terrain(), hs.east_m, hs.north_m));
  if (!o_.quiet)
    std::printf("t=%8.2f s     hazard: map %d %s, site (%.1f E, %.1f N) m, slope %.2f deg, roughness %.3f m, "
                "clearance %.1f m, %.0f ms\n",
                t, id, hs.status == 0 ? "safe" : "NO SAFE SITE", hs.east_m, hs.north_m, hs.slope_deg, hs.roughness_m,
                hs.clearance_m, hs.process_ms);
  return rel;
}

}  // namespace harness
