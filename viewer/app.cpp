#include "viewer/app.h"

#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "core/atomic_file.h"
#include "core/input_file.h"
#include "core/numeric.h"
#include "selection/quality.h"
#include "session/run.h"

namespace sketchbone::viewer {

using Eigen::Vector2d;
using Eigen::Vector3d;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

const std::vector<std::pair<InputEvent::Type, std::string>> kTypeNames = {
    {InputEvent::Type::kMouseDown, "mouse_down"},
    {InputEvent::Type::kMouseUp, "mouse_up"},
    {InputEvent::Type::kMouseMove, "mouse_move"},
    {InputEvent::Type::kScroll, "scroll"},
    {InputEvent::Type::kKey, "key"},
    {InputEvent::Type::kDrop, "drop"},
    {InputEvent::Type::kQuit, "quit"}};

// Whether two resolve settings are the same as a session file writes them.
bool same_resolve(const std::optional<session::ResolveOptions>& a,
                  const std::optional<session::ResolveOptions>& b) {
  if (a.has_value() != b.has_value()) return false;
  return !a || (a->pose == b->pose && a->surface == b->surface &&
                a->max_fit_loss_px == b->max_fit_loss_px && a->max_passes == b->max_passes);
}

}  // namespace

Result<std::vector<InputEvent>> read_events(const std::string& path) {
  auto text = read_input_file(path, {"unreadable_replay", "replay file", 64 << 20});
  if (!text.ok()) return text.error();
  std::vector<InputEvent> events;
  try {
    const json j = json::parse(*text);
    for (const auto& e : j.at("events")) {
      InputEvent ev;
      const std::string type = e.at("type").get<std::string>();
      const auto it = std::find_if(kTypeNames.begin(), kTypeNames.end(),
                                   [&](const auto& t) { return t.second == type; });
      if (it == kTypeNames.end())
        return make_error("malformed_replay", "unknown event type \"" + type + "\"");
      ev.type = it->first;
      ev.frame = e.value("frame", 0);
      ev.x = e.value("x", 0.0);
      ev.y = e.value("y", 0.0);
      ev.button = e.value("button", 0);
      ev.key = e.value("key", 0);
      ev.mods = e.value("mods", 0);
      ev.scroll = e.value("scroll", 0.0);
      ev.path = e.value("path", std::string());
      ev.busy_frame = e.value("busy_frame", -1);
      if (!std::isfinite(ev.x) || !std::isfinite(ev.y) || !std::isfinite(ev.scroll))
        return make_error("malformed_replay", "an event has a coordinate that is not a number");
      events.push_back(ev);
    }
  } catch (const std::exception& e) {
    return make_error("malformed_replay", "the replay file is not usable: " + printable(e.what()));
  }
  std::stable_sort(events.begin(), events.end(),
                   [](const InputEvent& a, const InputEvent& b) { return a.frame < b.frame; });
  return events;
}

json events_json(const std::vector<InputEvent>& events) {
  json a = json::array();
  for (const auto& e : events) {
    const auto it = std::find_if(kTypeNames.begin(), kTypeNames.end(),
                                 [&](const auto& t) { return t.first == e.type; });
    json j = {{"frame", e.frame}, {"type", it->second}};
    if (e.busy_frame >= 0) j["busy_frame"] = e.busy_frame;
    if (e.type == InputEvent::Type::kKey) {
      j["key"] = e.key;
      j["mods"] = e.mods;
    } else if (e.type == InputEvent::Type::kDrop) {
      j["path"] = e.path;
    } else if (e.type != InputEvent::Type::kQuit) {
      j["x"] = e.x;
      j["y"] = e.y;
      j["button"] = e.button;
      if (e.type == InputEvent::Type::kScroll) j["scroll"] = e.scroll;
    }
    a.push_back(j);
  }
  return {{"events", a}};
}

// ---------------------------------------------------------------------------------------

Camera OrbitCamera::camera() const {
  Camera c;
  c.target = target;
  c.eye = eye;
  c.up = up;
  c.fov_y_deg = fov_y_deg;
  c.width = width;
  c.height = height;
  c.near_clip = near_clip;
  return c;
}

OrbitCamera OrbitCamera::of(const Camera& c) {
  OrbitCamera o;
  o.target = c.target;
  o.eye = c.eye;
  o.up = c.up;
  o.fov_y_deg = c.fov_y_deg;
  o.width = c.width;
  o.height = c.height;
  o.near_clip = c.near_clip;
  return o;
}

Eigen::Quaterniond OrbitCamera::orientation() const {
  const auto f = camera_frame(camera());
  Eigen::Matrix3d m;
  m << f.right, f.up, -f.forward;
  return Eigen::Quaterniond(m).normalized();
}

void OrbitCamera::orient(const Eigen::Quaterniond& q, double d) {
  eye = target + d * (q * Vector3d::UnitZ());
  up = q * Vector3d::UnitY();
}

OrbitCamera OrbitCamera::framing(const Eigen::AlignedBox3d& bounds, int width, int height) {
  OrbitCamera o;
  o.width = width;
  o.height = height;
  if (bounds.isEmpty()) return o;
  const Eigen::Quaterniond q = o.orientation();  // the default view's
  o.target = bounds.center();
  const double radius = std::max(0.5 * bounds.diagonal().norm(), 1e-9);
  const double half = 0.5 * o.fov_y_deg * kDeg;
  const double aspect = static_cast<double>(width) / std::max(height, 1);
  o.orient(q, 1.1 * radius / std::sin(std::min(half, std::atan(aspect * std::tan(half)))));
  return o;
}

void OrbitCamera::orbit(double dx, double dy) {
  const Eigen::Quaterniond q = orientation();
  const Eigen::Quaterniond yaw(Eigen::AngleAxisd(-0.4 * dx * kDeg, Vector3d::UnitY()));
  const Eigen::Quaterniond pitch(Eigen::AngleAxisd(-0.4 * dy * kDeg, Vector3d::UnitX()));
  const Eigen::Quaterniond turned = (yaw * q * pitch).normalized();
  // Upright, a turntable stops short of the poles instead of turning over.
  const bool upright = (q * Vector3d::UnitY()).y() > 0;
  orient(upright && (turned * Vector3d::UnitY()).y() < std::sin(kDeg) ? (yaw * q).normalized()
                                                                      : turned,
         distance());
}

void OrbitCamera::pan(double dx, double dy) {
  const auto f = camera_frame(camera());
  const double per_px = 2 * distance() * std::tan(0.5 * fov_y_deg * kDeg) / std::max(height, 1);
  const Vector3d shift = per_px * (-dx * f.right + dy * f.up);
  target += shift;
  eye += shift;
}

void OrbitCamera::zoom(double steps) { eye = target + std::pow(0.9, steps) * (eye - target); }

void OrbitCamera::standard_view(int which) {
  static const std::map<int, std::pair<double, double>> kViews = {
      {1, {0, 0}}, {3, {90, 0}}, {7, {0, 89}}, {9, {180, 0}}};
  const auto it = kViews.find(which);
  const auto [yaw, pitch] = it != kViews.end() ? it->second : std::pair(20.0, 10.0);
  orient(Eigen::Quaterniond(Eigen::AngleAxisd(yaw * kDeg, Vector3d::UnitY()) *
                            Eigen::AngleAxisd(-pitch * kDeg, Vector3d::UnitX())),
         std::max(distance(), 1e-9));
}

void OrbitCamera::turn_about(const Vector3d& pivot, const Eigen::Quaterniond& turn) {
  *this = of(turned_about(camera(), pivot, turn));
}

// ---------------------------------------------------------------------------------------

Result<std::unique_ptr<App>> App::open(const session::MeshSource& source, int width, int height,
                                       Progress* progress) {
  auto session = session::Session::open(source, progress);
  if (!session.ok()) return session.error();
  std::unique_ptr<App> app(new App());
  app->session_ = std::move(session).value();
  app->source_ = source;
  Eigen::AlignedBox3d box;
  for (auto v : app->session_->mesh().vertices()) box.extend(position(app->session_->mesh(), v));
  app->view_ = OrbitCamera::framing(box, width, height);
  app->status_ = std::to_string(app->session_->mesh().n_faces()) + " faces";
  return app;
}

Result<std::unique_ptr<App>> App::open_session(const std::string& path, int width, int height,
                                               Progress* progress) {
  auto spec = session::read_session_file(path);
  if (!spec.ok()) return spec.error();
  auto opened = open(spec->mesh, width, height, progress);
  if (!opened.ok()) return opened.error();
  App& app = **opened;
  app.resolve_after_deform_ = spec->resolve_after_deform;
  app.session_->set_auto_resolve(spec->resolve_after_deform);
  app.auto_resolve_ = spec->resolve_after_deform.has_value();
  app.view_ = OrbitCamera::of(spec->camera);
  app.initial_camera_ = app.recorded_camera_ = spec->camera;
  if (auto ok = app.session_->set_camera(spec->camera); !ok.ok()) return ok.error();
  if (progress && !spec->steps.empty()) progress->stage("replaying the session's steps");
  for (std::size_t i = 0; i < spec->steps.size(); ++i) {
    const session::Step& step = spec->steps[i];
    if (session::writes_file(step)) continue;  // the viewer writes files when asked to
    if (auto ok = session::apply_step(*app.session_, step); !ok.ok()) {
      return make_error(ok.error().code, "step " + std::to_string(i) + " (" +
                                             session::step_kind(step) + "): " + ok.error().message);
    }
    // What the panel shows follows the steps.
    if (const auto* c = std::get_if<session::CameraStep>(&step)) {
      app.view_ = OrbitCamera::of(c->camera);
      app.recorded_camera_ = c->camera;
    } else if (const auto* sel = std::get_if<session::SelectStep>(&step)) {
      app.mode_ = Mode::kSelect;
      app.one_stroke_ = sel->request.strokes.size() == 1;
      if (sel->request.method) app.method_ = *sel->request.method;
      app.bones_ = sel->request.bones;
    } else if (std::holds_alternative<session::DeformStep>(step)) {
      app.mode_ = Mode::kDeform;
    }
    app.record(step);
    if (progress) progress->fraction(static_cast<double>(i + 1) / static_cast<double>(spec->steps.size()));
  }
  app.dirty_ = true;
  app.status_ = "session " + path + " replayed";
  return opened;
}

void App::open_file(const std::string& path) {
  if (busy()) return;  // (the work in the background holds this session)
  if (on_open) {
    status_ = "opening " + path;
    return on_open(path);
  }
  auto opened = path.ends_with(".json") ? App::open_session(path, view_.width, view_.height)
                                        : App::open({path, "", 0}, view_.width, view_.height);
  if (!opened.ok()) return report(opened.error(), "");
  auto handler = std::move(on_screenshot);
  const std::string out = out_dir;
  const bool background = in_background;
  *this = std::move(**opened);
  on_screenshot = std::move(handler);
  out_dir = out;
  in_background = background;
  status_ = "opened " + path;
}

void App::report(const Status& status, const std::string& done) {
  if (status.ok()) {
    error_.clear();
    if (!done.empty()) status_ = done;
  } else {
    error_ = status.error().code + ": " + status.error().message;
  }
}

void App::sync_camera() {
  const Camera c = view_.camera();
  if (!initial_camera_) initial_camera_ = c;
  if (recorded_camera_ && *recorded_camera_ == c) return;
  (void)session_->set_camera(c);
  if (recorded_camera_ || *initial_camera_ != c) record(session::CameraStep{c});
  recorded_camera_ = c;
}

void App::record(session::Step step) { steps_.push_back(std::move(step)); }

void App::handle(const InputEvent& e) {
  if (busy()) {  // (the window holds input back meanwhile; a quit given here waits for it)
    if (e.type == InputEvent::Type::kQuit) quit = true;
    return;
  }
  const Vector2d at(e.x, e.y);
  switch (e.type) {
    case InputEvent::Type::kMouseDown:
      dragging_ = e.button;
      last_ = at;
      if (e.button == 0) {
        drawing_.assign(1, at);
        drawn_parts_.clear();
        drawing_surface_.clear();
        stop_turning();
        hold_at_ = pen_from_ = at;
        pen_dir_.setZero();
        stroke_px_ = 0;
        add_surface_point(at);
        overlay_dirty_ = true;
      }
      break;
    case InputEvent::Type::kMouseMove:
      if (dragging_ == 0) {  // (Escape may have dropped the stroke mid-drag)
        if (drawing_.empty() || (at - drawing_.back()).norm() >= 1) {
          drawing_.push_back(at);
          add_surface_point(at);
        }
        stroke_px_ += (at - last_).norm();
        if ((at - pen_from_).norm() >= 3) {  // the way the pen goes, over the last pixels
          pen_dir_ = (at - pen_from_).normalized();
          pen_from_ = at;
        }
        if ((at - hold_at_).norm() > 3) {  // moving on: not held
          hold_at_ = at;
          stop_turning();
        }
        overlay_dirty_ = true;
      } else if (dragging_ == 1) {
        view_.orbit(at.x() - last_.x(), at.y() - last_.y());
      } else if (dragging_ == 2) {
        view_.pan(at.x() - last_.x(), at.y() - last_.y());
      }
      last_ = at;
      break;
    case InputEvent::Type::kMouseUp:
      if (dragging_ == 0 && e.button == 0) {
        if (drawing_.empty() || (at - drawing_.back()).norm() >= 1) drawing_.push_back(at);
        if (view_.near_clip > 0) {  // the turn's clip: the last part is seen through it
          if (!drawing_.empty()) drawn_parts_.push_back({view_.camera(), std::move(drawing_)});
          drawing_.clear();
          view_.near_clip = 0;
        }
        finish_stroke();
      }
      dragging_ = -1;
      break;
    case InputEvent::Type::kScroll:
      view_.zoom(e.scroll);
      break;
    case InputEvent::Type::kDrop:
      open_file(e.path);
      break;
    case InputEvent::Type::kQuit:
      quit = true;
      break;
    case InputEvent::Type::kKey: {
      const bool ctrl = e.mods & keys::kControl, shift = e.mods & keys::kShift;
      const std::string dir = out_dir + "/";
      if (ctrl && e.key == 'Z') {
        shift ? redo() : undo();
      } else if (ctrl && e.key == 'S') {
        save_session(dir + "session.json");
      } else if (ctrl && e.key == 'M') {
        save_mesh(dir + "mesh.obj");
      } else if (ctrl && e.key == 'E') {
        export_gltf(dir + "rig.glb");
      } else if (e.key == keys::kF12) {
        // (the next number with no file yet: another app opened in this window, or a window
        // of an earlier run with the same folder, never draws over a screenshot)
        std::string path;
        std::error_code error;
        do {
          path = dir + "screenshot-" + std::to_string(++screenshots_) + ".png";
        } while (std::filesystem::exists(path, error));
        if (on_screenshot) on_screenshot(path);
      } else if (e.key == keys::kTab) {
        set_mode(mode_ == Mode::kSelect ? Mode::kDeform : Mode::kSelect);
      } else if (e.key == keys::kEscape) {
        clear_strokes();
      } else if (e.key == 'T') {
        set_auto_turn(!auto_turn_);
      } else if (e.key == 'O') {
        set_one_stroke(!one_stroke_);
      } else if (e.key == 'N') {
        interpretation(+1);
      } else if (e.key == 'P') {
        interpretation(-1);
      } else if (e.key == 'R') {
        resolve();
      } else if (e.key == 'K') {
        key();
      } else if (e.key == 'C') {  // the next chain
        const auto& st = session_->state();
        if (!st.chains.empty()) choose_chain((st.current + 1) % static_cast<int>(st.chains.size()));
      } else if (e.key == 'A') {
        set_auto_resolve(!auto_resolve_);
      } else if (e.key == 'W') {
        wireframe_ = !wireframe_;
      } else if (e.key == 'F') {
        const int w = view_.width, h = view_.height;
        view_ = OrbitCamera::framing(scene().bounds, w, h);
      } else if (e.key >= '0' && e.key <= '9') {
        view_.standard_view(e.key - '0');
      }
      break;
    }
  }
}

void App::finish_stroke() {
  selection::ScreenStroke stroke = std::move(drawing_);
  std::vector<selection::StrokeView> parts = std::move(drawn_parts_);
  std::vector<Vector3d> surface = std::move(drawing_surface_);
  drawing_.clear();
  drawn_parts_.clear();
  drawing_surface_.clear();
  overlay_dirty_ = true;
  std::size_t pixels = stroke.size();
  for (const auto& p : parts) pixels += p.pixels.size();
  if (pixels < 2) {  // a click: on a bone, its chain becomes the current one
    if (parts.empty() && !stroke.empty()) pick_chain(stroke.front());
    return;
  }
  sync_camera();
  if (mode_ == Mode::kDeform) {
    // A deform that resolves after itself may take long: it is counted and runs in the
    // background (when the app does so); one that does not is quick, and runs at once.
    if (const auto& after = session_->auto_resolve()) session_->set_auto_resolve(counted(*after));
    run_work(
        session_->auto_resolve() ? "deforming and resolving intersections" : "deforming",
        session_->auto_resolve().has_value(), [this, stroke] { return session_->deform(stroke); },
        [this, stroke](const Status& s) {
          report(s, "");
          if (!s.ok()) return;
          session::DeformStep d;
          d.target = stroke;
          // Said only where it differs from the session file's resolve_after_deform.
          if (!same_resolve(session_->auto_resolve(), resolve_after_deform_))
            d.resolve.emplace(session_->auto_resolve());
          record(std::move(d));
          const auto& st = session_->state();
          std::ostringstream msg;
          msg.precision(3);
          msg << "deform: fit " << st.deform->fit.rms_px << " px, "
              << st.deform->timings_ms.back().second << " ms";
          if (st.resolve)
            msg << "; intersections " << st.resolve->before.intersecting_face_pairs << " -> "
                << st.resolve->after.intersecting_face_pairs;
          status_ = msg.str();
          dirty_ = true;
        });
    return;
  }
  // (a first stroke of two with no point on the mesh is said at once, not after the second)
  const bool on_mesh = !parts.empty() || !surface.empty();
  if (!stroke.empty()) parts.push_back({view_.camera(), std::move(stroke)});
  if (!one_stroke_ && pending_.empty() && !on_mesh) {
    report(make_error("stroke_misses_mesh",
                      "first stroke: no point of it lies on the mesh: draw it across the limb"),
           "");
    status_ = "draw two strokes, one across each end of the limb";
    return;
  }
  pending_.push_back(std::move(parts));
  pending_surface_.push_back(std::move(surface));
  if (!one_stroke_ && pending_.size() < 2) {
    error_.clear();  // (what an earlier action refused is past)
    status_ = "first stroke drawn: draw the second across the other end";
    return;
  }
  // A stroke drawn through the current view is its pixels; one drawn through others (the
  // view turned while it was drawn, or changed after it) keeps its views.
  session::SelectRequest req;
  const Camera now = view_.camera();
  for (const auto& views : pending_) {
    if (views.size() == 1 && views.front().camera == now) {
      req.strokes.push_back(views.front().pixels);
      req.turning.emplace_back();
      continue;
    }
    req.strokes.emplace_back();
    req.turning.push_back(views);
  }
  if (std::all_of(req.turning.begin(), req.turning.end(),
                  [](const auto& views) { return views.empty(); }))
    req.turning.clear();
  if (one_stroke_) req.method = method_;
  req.bones = bones_;
  pending_.clear();
  pending_surface_.clear();
  const Status s = session_->select(req);
  report(s, "");
  if (!s.ok()) {
    status_ = one_stroke_ ? "draw the stroke again, along the limb"
                          : "draw two strokes again, one across each end of the limb";
    return;
  }
  record(session::SelectStep{std::move(req)});
  const auto& selection = *session_->state().chain()->selection;
  std::ostringstream msg;
  msg.precision(3);
  double total = 0;  // the stages, one after another
  for (const auto& [stage, ms] : selection.timings_ms)
    if (stage != "total") total += ms;
  msg << "selected: " << selection.cuts.size() << " cuts, " << selection.roi.vertices.size()
      << " ROI vertices, " << selection.interpretations << " interpretations, " << total
      << " ms; chain " << session_->state().current;
  status_ = msg.str();
  dirty_ = true;
}

std::vector<std::string> App::warnings() const {
  if (!session_) return {};
  const auto& state = session_->state();
  const auto* chain = state.chain();
  if (!chain || !chain->selection) return {};
  auto all = selection::all_warnings(*chain->selection);
  if (state.deform) all.insert(all.end(), state.deform->warnings.begin(), state.deform->warnings.end());
  return all;
}

void App::clear_strokes() {
  view_.near_clip = 0;
  drawing_.clear();
  drawn_parts_.clear();
  drawing_surface_.clear();
  pending_.clear();
  pending_surface_.clear();
  overlay_dirty_ = true;
}

void App::add_surface_point(const Vector2d& pixel) {
  if (mode_ != Mode::kSelect) return;
  const auto hit = session_->index().caster.intersect(pixel_ray(view_.camera(), pixel));
  if (hit) drawing_surface_.push_back(hit->point);
}

void App::set_auto_turn(bool on) {
  auto_turn_ = on;
  stop_turning();
  status_ = on ? "the mesh turns as the pen stays near its silhouette"
               : "the mesh stays still while a stroke is drawn";
}

void App::stop_turning() {
  dwell_s_ = 0;
  turn_.reset();
  turn_refused_ = false;
}

bool App::tick(double dt) {
  if (busy()) {  // work in the background: taken once it has ended
    if (job_->ended) finish_work();
    return true;
  }
  if (!auto_turn_ || mode_ != Mode::kSelect || one_stroke_ || dragging_ != 0 || drawing_.empty() ||
      !(dt > 0) || stroke_px_ < 10 || pen_dir_.squaredNorm() == 0) {
    stop_turning();  // (a stroke not yet drawn has no way round)
    return false;
  }
  const auto& index = session_->index();
  const Camera camera = view_.camera();
  if (!turn_) {
    const auto hit = selection::near_silhouette(index, camera, last_, pen_dir_, turn_options);
    if (!hit) {
      stop_turning();
      return false;
    }
    dwell_s_ += dt;
    if (dwell_s_ < turn_dwell_s) return true;
    auto turn =
        selection::start_section_turn(index, camera, last_, *hit, drawing_surface_, turn_options);
    if (!turn.ok()) {
      if (turn.error().code == "no_section") status_ = turn.error().message;
      turn_refused_ = true;
      return false;
    }
    turn_ = std::move(turn).value();
  }
  // The view turns; the pen goes on round the section as far as the new view shows it.
  // The part drawn through the old view ends where the pen was, a new part starts there.
  const auto next = selection::step_section_turn(index, *turn_, camera, dt, turn_options);
  if (!next) {
    // Hidden by another part, or turned away: the stroke goes on from here, in this view.
    status_ = "the turn stopped: the section goes on out of sight (draw on, or lift the pen)";
    stop_turning();
    turn_refused_ = true;
    return false;
  }
  if (turn_->pen != drawing_.back()) drawing_.push_back(turn_->pen);
  drawn_parts_.push_back({camera, std::move(drawing_)});
  view_ = OrbitCamera::of(next->camera);
  turn_->at = next->at;
  turn_->pen = next->pen;
  drawing_.assign(1, turn_->pen);
  add_surface_point(turn_->pen);
  overlay_dirty_ = true;
  return true;
}

void App::set_mode(Mode mode) {
  mode_ = mode;
  clear_strokes();
  status_ = mode == Mode::kSelect ? "select: draw across the limb's two ends"
                                  : "deform: draw where the limb's skeleton should go";
}

void App::set_one_stroke(bool one) {
  one_stroke_ = one;
  clear_strokes();
  status_ = one ? "one stroke: draw along the limb" : "two strokes: draw across the limb's ends";
}

void App::interpretation(int delta) {
  const auto& st = session_->state();
  if (!st.chain()) return report(make_error("no_selection", "select first"), "");
  const int n = st.chain()->selection->interpretations;
  choose_interpretation(std::clamp(st.chain()->interpretation + delta, 0, std::max(n - 1, 0)));
}

void App::choose_chain(int k) {
  const int before = session_->state().current;
  const Status s = session_->choose_chain(k);
  report(s, "chain " + std::to_string(k));
  if (!s.ok() || before == k) return;
  record(session::ChainStep{k});
  dirty_ = true;
}

std::optional<int> App::chain_at(const Eigen::Vector2d& pixel, double within_px) const {
  const auto& st = session_->state();
  const Camera camera = view_.camera();
  std::optional<int> best;
  double nearest = within_px;
  for (int c = 0; c < static_cast<int>(st.chains.size()); ++c) {
    const auto joints = session_->chain_joints(st, c);
    for (std::size_t j = 0; j + 1 < joints.size(); ++j) {
      const auto a = project_to_pixel(camera, joints[j]),
                 b = project_to_pixel(camera, joints[j + 1]);
      if (!a || !b) continue;
      const Eigen::Vector2d ab = *b - *a;
      const double t = ab.squaredNorm() > 0
                           ? std::clamp((pixel - *a).dot(ab) / ab.squaredNorm(), 0.0, 1.0)
                           : 0.0;
      const double d = (pixel - (*a + t * ab)).norm();
      if (d < nearest) {
        nearest = d;
        best = c;
      }
    }
  }
  return best;
}

void App::pick_chain(const Eigen::Vector2d& pixel) {
  if (const auto c = chain_at(pixel)) choose_chain(*c);
}

void App::choose_interpretation(int k) {
  const Status s = session_->choose_interpretation(k);
  report(s, "interpretation " + std::to_string(k));
  if (!s.ok()) return;
  record(session::InterpretationStep{k});
  dirty_ = true;
}

void App::key() {
  const auto last = session_->last_key_time();
  const double time = last ? *last + 1 : 0;
  const Status s = session_->key(time);
  report(s, "");
  if (!s.ok()) return;
  record(session::KeyStep{time});
  char text[64];
  std::snprintf(text, sizeof text, "keyframe %zu at %g s", session_->keyframes().size(), time);
  status_ = text;
}

void App::resolve() {
  run_work(
      "resolving intersections", true,
      [this, options = counted({})] { return session_->resolve_intersections(options); },
      [this](const Status& s) {
        report(s, "");
        if (!s.ok()) return;
        record(session::ResolveStep{});
        const auto& r = *session_->state().resolve;
        status_ = "intersections: " + std::to_string(r.before.intersecting_face_pairs) + " -> " +
                  std::to_string(r.after.intersecting_face_pairs) +
                  (r.resolved ? " (resolved)" : " (not resolved: see the report)");
        dirty_ = true;
      });
}

deform::ResolveOptions App::counted(deform::ResolveOptions options) {
  options.progress = &job_->passes;
  return options;
}

void App::run_work(std::string what, bool may_take_long, std::function<Status()> work,
                   std::function<void(const Status&)> done) {
  if (busy()) return;
  Job& job = *job_;
  job.what = std::move(what);
  job.passes = 0;
  job.done = std::move(done);
  job.ended = false;
  if (!in_background || !may_take_long) {
    job.status = work();
    job.ended = true;
    finish_work();
    return;
  }
  job.thread = std::thread([&job, work = std::move(work)] {
    try {
      job.status = work();
    } catch (const std::exception& e) {  // (bad_alloc on a big mesh: a message, not an end)
      job.status = make_error("internal_error", std::string("the work failed: ") + e.what());
    }
    job.ended = true;
  });
}

void App::finish_work() {
  Job& job = *job_;
  if (job.thread.joinable()) job.thread.join();
  if (!job.ended || !job.done) return;
  auto done = std::move(job.done);
  job.done = nullptr;
  job.what.clear();
  done(job.status);
}

void App::set_auto_resolve(bool on) {
  auto_resolve_ = on;
  session_->set_auto_resolve(on ? std::optional(deform::ResolveOptions{}) : std::nullopt);
  status_ = on ? "intersections resolved after every deform" : "intersections left as posed";
}

void App::undo() {
  const Status s = session_->undo();
  report(s, "undone");
  if (!s.ok()) return;
  record(session::UndoStep{});
  dirty_ = true;
}

void App::redo() {
  const Status s = session_->redo();
  report(s, "redone");
  if (!s.ok()) return;
  record(session::RedoStep{});
  dirty_ = true;
}

void App::save_session(const std::string& path) {
  session::SessionSpec spec;
  spec.mesh = source_;
  if (spec.mesh.builtin.empty())  // the file may be saved anywhere
    spec.mesh.path = std::filesystem::absolute(source_.path).lexically_normal().string();
  spec.resolve_after_deform = resolve_after_deform_;
  spec.camera = initial_camera_ ? *initial_camera_ : view_.camera();
  spec.steps = steps_;
  report(write_text_atomically(path, session::write_session(spec)), "session saved to " + path);
}

void App::save_mesh(const std::string& path) {
  report(sketchbone::save_mesh(session_->current_mesh(), path), "mesh saved to " + path);
}

void App::export_gltf(const std::string& path) {
  report(session_->export_gltf(path), "glTF written to " + path);
}

const Scene& App::scene(bool* geometry, bool* overlays) {
  const bool rebuild = dirty_ && !busy();  // (not while work in the background changes it)
  if (geometry) *geometry = rebuild;
  if (overlays) *overlays = rebuild || overlay_dirty_;
  if (rebuild) {
    scene_ = build_scene(*session_);
    overlay_dirty_ = true;
    dirty_ = false;
  }
  if (overlay_dirty_) {
    overlay_dirty_ = false;
    std::erase_if(scene_.screen_lines,
                  [](const ScreenLine& l) { return l.layer == Layer::kDrawing; });
    std::erase_if(scene_.lines, [](const Polyline& l) { return l.layer == Layer::kDrawing; });
    // Strokes as drawn (the part through this view) and where they lie on the surface.
    for (const auto& s : pending_surface_) scene_.lines.push_back({Layer::kDrawing, s, 3});
    if (drawing_surface_.size() > 1) scene_.lines.push_back({Layer::kDrawing, drawing_surface_, 3});
    if (drawing_.size() > 1) scene_.screen_lines.push_back({Layer::kDrawing, drawing_, 2});
  }
  return scene_;
}

}  // namespace sketchbone::viewer
