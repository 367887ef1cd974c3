#include "viewer/window.h"

#include <epoxy/gl.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include <algorithm>
#include <filesystem>
#include <array>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <deque>
#include <optional>
#include <mutex>
#include <thread>

#include "core/stage_clock.h"
#include "selection/one_stroke.h"
#include "viewer/app.h"
#include "viewer/offscreen.h"
#include "viewer/renderer.h"

namespace sketchbone::viewer {

namespace {

// What the callbacks feed: input events for the app (those ImGui does not take).
struct Input {
  std::deque<InputEvent> queue;
  double scale_x = 1, scale_y = 1;  // window to framebuffer pixels
};

Input& input_of(GLFWwindow* w) { return *static_cast<Input*>(glfwGetWindowUserPointer(w)); }

int mods_of(int glfw_mods) {
  return (glfw_mods & GLFW_MOD_SHIFT ? keys::kShift : 0) |
         (glfw_mods & GLFW_MOD_CONTROL ? keys::kControl : 0);
}

void on_mouse_button(GLFWwindow* w, int button, int action, int) {
  if (ImGui::GetCurrentContext() && ImGui::GetIO().WantCaptureMouse) return;
  double x = 0, y = 0;
  glfwGetCursorPos(w, &x, &y);
  InputEvent e;
  e.type = action == GLFW_PRESS ? InputEvent::Type::kMouseDown : InputEvent::Type::kMouseUp;
  e.button = button == GLFW_MOUSE_BUTTON_LEFT ? 0 : button == GLFW_MOUSE_BUTTON_RIGHT ? 1 : 2;
  e.x = x * input_of(w).scale_x;
  e.y = y * input_of(w).scale_y;
  input_of(w).queue.push_back(e);
}

void on_cursor(GLFWwindow* w, double x, double y) {
  InputEvent e;
  e.type = InputEvent::Type::kMouseMove;
  e.x = x * input_of(w).scale_x;
  e.y = y * input_of(w).scale_y;
  input_of(w).queue.push_back(e);
}

void on_scroll(GLFWwindow* w, double, double dy) {
  if (ImGui::GetCurrentContext() && ImGui::GetIO().WantCaptureMouse) return;
  InputEvent e;
  e.type = InputEvent::Type::kScroll;
  e.scroll = dy;
  input_of(w).queue.push_back(e);
}

void on_key(GLFWwindow* w, int key, int, int action, int mods) {
  if (action != GLFW_PRESS) return;
  if (ImGui::GetCurrentContext() && ImGui::GetIO().WantCaptureKeyboard) return;
  InputEvent e;
  e.type = InputEvent::Type::kKey;
  e.key = key;
  e.mods = mods_of(mods);
  input_of(w).queue.push_back(e);
}

void on_drop(GLFWwindow* w, int count, const char** paths) {
  if (count < 1) return;
  InputEvent e;
  e.type = InputEvent::Type::kDrop;
  e.path = paths[0];
  input_of(w).queue.push_back(e);
}

// The default framebuffer's back buffer as a PNG.
Status screenshot(int width, int height, const std::string& path) {
  Image image;
  image.width = width;
  image.height = height;
  std::vector<std::uint8_t> bottom_up(static_cast<std::size_t>(3 * width * height));
  glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
  glReadBuffer(GL_BACK);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, width, height, GL_RGB, GL_UNSIGNED_BYTE, bottom_up.data());
  image.rgb.resize(bottom_up.size());
  const std::size_t row = static_cast<std::size_t>(3 * width);
  for (int y = 0; y < height; ++y)
    std::copy_n(bottom_up.begin() + static_cast<std::ptrdiff_t>((height - 1 - y) * row), row,
                image.rgb.begin() + static_cast<std::ptrdiff_t>(y * row));
  return write_png(image, path);
}

// Opens a mesh or a session on a thread, so that the window goes on drawing and says what
// it is doing meanwhile (reading a large mesh and building its index takes seconds): the
// loader's stage and how far it is, as a bar.
class Loader final : public Progress {
 public:
  ~Loader() {
    if (thread_.joinable()) thread_.join();
  }
  void start(const session::MeshSource& source, int width, int height) {
    what_ = source.path.empty() ? source.builtin : source.path;
    started_ = std::chrono::steady_clock::now();
    ready_ = false;
    stage("opening");
    thread_ = std::thread([this, source, width, height] {
      result_ = source.path.ends_with(".json") ? App::open_session(source.path, width, height, this)
                                               : App::open(source, width, height, this);
      ready_ = true;
    });
  }
  // Progress, from the loading thread.
  void stage(std::string_view name) override {
    std::lock_guard lock(mutex_);
    stage_ = name;
    fraction_ = -1;
  }
  void fraction(double done) override {
    std::lock_guard lock(mutex_);
    fraction_ = done;
  }
  bool busy() const { return thread_.joinable(); }
  bool ready() const { return ready_; }
  Result<std::unique_ptr<App>> take() {
    thread_.join();
    return std::move(*result_);
  }
  void indicator(int fw, int fh) const {
    ImGui::SetNextWindowPos(ImVec2(0.5f * fw, 0.5f * fh), ImGuiCond_Always, ImVec2(0.5f, 0.5f));
    ImGui::Begin("loading", nullptr, ImGuiWindowFlags_AlwaysAutoResize);
    const double s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
    std::string stage;
    double fraction;
    {
      std::lock_guard lock(mutex_);
      stage = stage_;
      fraction = fraction_;
    }
    ImGui::Text("loading %s: %s %c", what_.c_str(), stage.c_str(), "|/-\\"[static_cast<int>(s * 8) % 4]);
    if (fraction >= 0) ImGui::ProgressBar(static_cast<float>(fraction), ImVec2(360, 0));
    ImGui::End();
  }

 private:
  std::thread thread_;
  std::atomic<bool> ready_{false};
  std::optional<Result<std::unique_ptr<App>>> result_;
  std::string what_;
  std::chrono::steady_clock::time_point started_;
  mutable std::mutex mutex_;
  std::string stage_;
  double fraction_ = -1;
};

// What the panel keeps between frames (ImGui's text field writes into a buffer).
struct PanelState {
  std::array<char, 1024> path{};  // the path typed to open
};

// While the app works in the background (a resolve): what it does and how far, in place
// of the panel, whose controls would read the session meanwhile.
void progress(const App& app, double frame_ms) {
  ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize(ImVec2(300, 0), ImGuiCond_FirstUseEver);
  ImGui::Begin("sketchbone", nullptr, ImGuiWindowFlags_AlwaysAutoResize);
  const int most = deform::most_progress(deform::ResolveOptions());
  const int done = app.busy_passes();
  char text[96];
  std::snprintf(text, sizeof text, "%d of at most %d", done, most);
  ImGui::Text("%s...", app.busy_with().c_str());
  ImGui::ProgressBar(std::min(1.0f, static_cast<float>(done) / static_cast<float>(most)),
                     ImVec2(280, 0), text);
  ImGui::Text("%.1f ms per frame (%.0f fps)", frame_ms, frame_ms > 0 ? 1000 / frame_ms : 0.0);
  ImGui::End();
}

void panel(App& app, PanelState& state, double frame_ms) {
  if (app.busy()) {
    progress(app, frame_ms);
    return;
  }
  ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize(ImVec2(300, 0), ImGuiCond_FirstUseEver);
  ImGui::Begin("sketchbone", nullptr, ImGuiWindowFlags_AlwaysAutoResize);
  int mode = app.mode() == Mode::kSelect ? 0 : 1;
  if (ImGui::RadioButton("select", &mode, 0)) app.set_mode(Mode::kSelect);
  ImGui::SameLine();
  if (ImGui::RadioButton("deform", &mode, 1)) app.set_mode(Mode::kDeform);
  bool one = app.one_stroke();
  if (ImGui::Checkbox("one stroke (along the limb)", &one)) app.set_one_stroke(one);
  if (!app.one_stroke()) {
    bool turn = app.auto_turn();
    if (ImGui::Checkbox("turn at the silhouette", &turn)) app.set_auto_turn(turn);
  }
  if (app.one_stroke()) {
    static const char* kMethods[] = {"dp", "normals", "local", "sweep", "cluster"};
    int current = 0;
    for (int i = 0; i < 5; ++i)
      if (selection::method_name(app.method()) == kMethods[i]) current = i;
    if (ImGui::Combo("method", &current, kMethods, 5))
      app.method() = *selection::parse_one_stroke_method(kMethods[current]);
  }
  ImGui::SliderInt("bones (0: auto)", &app.bones(), 0, 12);
  const auto& st = app.session().state();
  if (const session::Chain* chain = st.chain()) {
    const int n = chain->selection->interpretations;
    ImGui::Text("interpretation %d of %d", chain->interpretation + 1, n);
    if (ImGui::Button("previous")) app.interpretation(-1);
    ImGui::SameLine();
    if (ImGui::Button("next")) app.interpretation(+1);
    int k = chain->interpretation;
    if (n > 1 && ImGui::SliderInt("##interpretation", &k, 0, n - 1)) app.choose_interpretation(k);
    if (ImGui::TreeNode("cost by criterion")) {
      for (const auto& [name, cost] : chain->selection->cost_by_criterion)
        ImGui::Text("%-14s %.4g", name.c_str(), cost);
      ImGui::TreePop();
    }
  }
  if (!st.chains.empty()) {  // the skeleton's chains: click one (or its bones) to pose it
    ImGui::Separator();
    ImGui::TextUnformatted("chains (C: next; click a bone)");
    for (int c = 0; c < static_cast<int>(st.chains.size()); ++c) {
      const session::Chain& chain = st.chains[c];
      char label[96];
      if (chain.parent.chain < 0) {
        std::snprintf(label, sizeof label, "chain %d: %d bones, on the mesh", c,
                      chain.rig->bones());
      } else {
        std::snprintf(label, sizeof label, "chain %d: %d bones, on chain %d bone %d", c,
                      chain.rig->bones(), chain.parent.chain, chain.parent.bone);
      }
      if (ImGui::Selectable(label, c == st.current)) app.choose_chain(c);
    }
  }
  ImGui::Separator();
  if (ImGui::Button("resolve intersections")) app.resolve();
  if (app.busy()) {  // it started: the rest of the panel would read the session meanwhile
    ImGui::End();
    return;
  }
  ImGui::SameLine();
  if (ImGui::Button("key")) app.key();
  bool autoresolve = app.auto_resolve();
  if (ImGui::Checkbox("after every deform", &autoresolve)) app.set_auto_resolve(autoresolve);
  if (ImGui::Button("undo")) app.undo();
  ImGui::SameLine();
  if (ImGui::Button("redo")) app.redo();
  ImGui::Separator();
  // Open a mesh or a session by its path (or drop it on the window).
  char* path = state.path.data();
  ImGui::SetNextItemWidth(200);
  const bool entered =
      ImGui::InputText("##path", path, state.path.size(), ImGuiInputTextFlags_EnterReturnsTrue);
  ImGui::SameLine();
  if ((ImGui::Button("open") || entered) && path[0] != 0) app.open_file(path);
  const std::string dir = app.out_dir + "/";
  if (ImGui::Button("save session")) app.save_session(dir + "session.json");
  ImGui::SameLine();
  if (ImGui::Button("save mesh")) app.save_mesh(dir + "mesh.obj");
  ImGui::SameLine();
  if (ImGui::Button("glTF")) app.export_gltf(dir + "rig.glb");
  ImGui::Separator();
  // Wrapped at the panel's own width: a long message (an error's advice) neither widens
  // the panel over the model nor leaves it wide after.
  constexpr float kTextWidth = 340;
  ImGui::PushTextWrapPos(ImGui::GetCursorPosX() + kTextWidth);
  ImGui::TextWrapped("%s", app.status().c_str());
  if (!app.error().empty()) {
    ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(0.9f, 0.1f, 0.1f, 1));
    ImGui::TextWrapped("%s", app.error().c_str());
    ImGui::PopStyleColor();
  }
  for (const auto& warning : app.warnings()) {
    ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(0.85f, 0.5f, 0.0f, 1));
    ImGui::TextWrapped("warning: %s", warning.c_str());
    ImGui::PopStyleColor();
  }
  ImGui::PopTextWrapPos();
  ImGui::Text("%.1f ms per frame (%.0f fps)", frame_ms, frame_ms > 0 ? 1000 / frame_ms : 0.0);
  ImGui::End();
}

}  // namespace

int run_view(const ViewOptions& options) {
  glfwSetErrorCallback(
      [](int code, const char* what) { std::fprintf(stderr, "GLFW %d: %s\n", code, what); });
  if (!glfwInit()) {
    std::fprintf(stderr,
                 "sketchbone view: no display. Run it under X (or xvfb-run), or draw pictures "
                 "without one: sketchbone run SESSION --out DIR --render view.png\n");
    return 1;
  }
  std::vector<InputEvent> replay;
  if (!options.replay.empty()) {
    auto events = read_events(options.replay);
    if (!events.ok()) {
      std::fprintf(stderr, "sketchbone view: %s\n", events.error().message.c_str());
      glfwTerminate();
      return 1;
    }
    replay = std::move(events).value();
  }
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_SAMPLES, 4);
  glfwWindowHint(GLFW_VISIBLE, options.hidden ? GLFW_FALSE : GLFW_TRUE);
  GLFWwindow* window =
      glfwCreateWindow(options.width, options.height, "sketchbone", nullptr, nullptr);
  if (!window) {
    std::fprintf(stderr, "sketchbone view: no OpenGL 3.3 core window\n");
    glfwTerminate();
    return 1;
  }
  glfwMakeContextCurrent(window);
  glfwSwapInterval(options.replay.empty() ? 1 : 0);
  Input input;
  glfwSetWindowUserPointer(window, &input);
  glfwSetMouseButtonCallback(window, on_mouse_button);
  glfwSetCursorPosCallback(window, on_cursor);
  glfwSetScrollCallback(window, on_scroll);
  glfwSetKeyCallback(window, on_key);
  glfwSetDropCallback(window, on_drop);
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGui::GetIO().IniFilename = nullptr;
  ImGui::StyleColorsLight();
  ImGui_ImplGlfw_InitForOpenGL(window, true);  // chains to the callbacks above
  ImGui_ImplOpenGL3_Init("#version 330 core");

  int exit_code = 0;
  {
    auto renderer = std::make_unique<Renderer>();
    // Loading (and indexing) a large mesh takes a while: the window says so meanwhile.
    int fw = 0, fh = 0;
    glfwGetFramebufferSize(window, &fw, &fh);
    session::MeshSource source{options.mesh, options.mesh.empty() ? options.builtin : "",
                               options.faces};
    if (source.path.empty() && source.builtin.empty()) source.builtin = "creature";
    Loader loader;
    loader.start(source, fw, fh);
    while (!loader.ready()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(15));
      glfwPollEvents();
      ImGui_ImplOpenGL3_NewFrame();
      ImGui_ImplGlfw_NewFrame();
      ImGui::NewFrame();
      loader.indicator(fw, fh);
      ImGui::Render();
      glViewport(0, 0, fw, fh);
      glClearColor(1, 1, 1, 1);
      glClear(GL_COLOR_BUFFER_BIT);
      ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
      glfwSwapBuffers(window);
    }
    auto loaded = loader.take();
    if (!loaded.ok()) {
      std::fprintf(stderr, "sketchbone view: %s: %s\n", loaded.error().code.c_str(),
                   loaded.error().message.c_str());
      exit_code = 2;
    } else {
      std::unique_ptr<App> current = std::move(loaded).value();
      std::string screenshot_path;
      // What the window gives every app it holds: where files go, screenshots, and files
      // opened on the loader's thread.
      auto attach = [&](App& a) {
        a.out_dir = options.out_dir;
        a.in_background = true;
        a.on_screenshot = [&](const std::string& path) { screenshot_path = path; };
        a.on_open = [&, w = fw, h = fh](const std::string& path) {
          if (!loader.busy()) loader.start({path, "", 0}, w, h);
        };
      };
      attach(*current);
      int frame = 0, busy_frame = 0, busy_screenshots = 0;
      std::size_t next_event = 0;
      std::deque<InputEvent> replayed;  // replay events due, not yet handled
      double frame_ms = 0;
      PanelState panel_state;
      std::vector<double> frame_times;
      while (!glfwWindowShouldClose(window) && !current->quit) {
        const auto t0 = std::chrono::steady_clock::now();
        glfwPollEvents();
        // A file opened from the window (taken once the app's work has ended).
        if (loader.busy() && loader.ready() && !current->busy()) {
          auto opened = loader.take();
          if (opened.ok()) {
            current = std::move(opened).value();
            attach(*current);
          } else {
            current->report_error(opened.error());
          }
        }
        App& app = *current;
        int ww = 0, wh = 0;
        glfwGetWindowSize(window, &ww, &wh);
        glfwGetFramebufferSize(window, &fw, &fh);
        input.scale_x = ww > 0 ? static_cast<double>(fw) / ww : 1;
        input.scale_y = wh > 0 ? static_cast<double>(fh) / wh : 1;
        app.view().width = fw;
        app.view().height = fh;
        // A replay is the only input, and waits while a file it opened loads (its frames
        // count from there on), so that its later events find the file open.
        // So does it, and input waits, while the app works in the background.
        const bool replaying = !options.replay.empty();
        const bool waiting = loader.busy() || app.busy();
        if (replaying) {
          input.queue.clear();
          while (!waiting && next_event < replay.size() && replay[next_event].busy_frame < 0 &&
                 replay[next_event].frame <= frame)
            replayed.push_back(replay[next_event++]);
        }
        std::deque<InputEvent>& events = replaying ? replayed : input.queue;
        // (while loading, the app is replaced; while it works, input waits in the queue)
        while (!events.empty() && !loader.busy() && !app.busy()) {
          app.handle(events.front());
          events.pop_front();
        }
        if (!replaying && loader.busy()) input.queue.clear();
        if (replaying) {
          // A screenshot of the progress of the app's work, at a frame of the work.
          if (app.busy()) {
            while (next_event < replay.size() && replay[next_event].busy_frame >= 0 &&
                   replay[next_event].busy_frame <= busy_frame) {
              if (replay[next_event].key == keys::kF12) {
                std::error_code error;
                do {  // (never over an earlier one, as the app's own)
                  screenshot_path = options.out_dir + "/screenshot-busy-" +
                                    std::to_string(++busy_screenshots) + ".png";
                } while (std::filesystem::exists(screenshot_path, error));
              }
              ++next_event;
            }
            ++busy_frame;
          } else {
            busy_frame = 0;
            for (; next_event < replay.size() && replay[next_event].busy_frame >= 0 &&
                   replay[next_event].frame < frame;
                 ++next_event)
              std::fprintf(stderr, "sketchbone view: no work in the background at busy frame %d\n",
                           replay[next_event].busy_frame);
          }
        }
        // A replay turns by a fixed step per frame, so that it does the same on any machine.
        app.tick(options.replay.empty() ? frame_ms / 1000 : 1.0 / 30);
        bool geometry = false, overlays = false;
        const Scene& scene = app.scene(&geometry, &overlays);
        if (geometry) {
          renderer->upload(scene);
        } else if (overlays) {
          renderer->upload_overlays(scene);
        }
        glBindFramebuffer(GL_FRAMEBUFFER, 0);
        RenderOptions ro;
        ro.wireframe = app.wireframe();
        renderer->draw(app.view().camera(), ro);
        ImGui_ImplOpenGL3_NewFrame();
        ImGui_ImplGlfw_NewFrame();
        ImGui::NewFrame();
        panel(app, panel_state, frame_ms);
        if (loader.busy()) loader.indicator(fw, fh);
        ImGui::Render();
        ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
        if (!screenshot_path.empty()) {
          const Status s = screenshot(fw, fh, screenshot_path);
          if (!s.ok()) std::fprintf(stderr, "sketchbone view: %s\n", s.error().message.c_str());
          screenshot_path.clear();
        }
        glfwSwapBuffers(window);
        frame_ms = ms_since(t0);
        frame_times.push_back(frame_ms);
        if (!loader.busy() && !app.busy()) ++frame;
        if (replaying && next_event >= replay.size() && replayed.empty() && !loader.busy() &&
            !app.busy() && !app.quit) {
          std::fprintf(stderr, "sketchbone view: the replay ended without a quit event\n");
          break;
        }
      }
      current->finish_work();  // (closed while it worked: it ends first)
      const App& app = *current;
      if (!app.error().empty())
        std::fprintf(stderr, "sketchbone view: last error: %s\n", app.error().c_str());
      if (!options.replay.empty() && !frame_times.empty()) {  // for the notes
        std::sort(frame_times.begin(), frame_times.end());
        std::printf("sketchbone view: %zu frames, median %.1f ms, %zu faces\n", frame_times.size(),
                    frame_times[frame_times.size() / 2], app.session().mesh().n_faces());
      }
    }
  }
  ImGui_ImplOpenGL3_Shutdown();
  ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext();
  glfwDestroyWindow(window);
  glfwTerminate();
  return exit_code;
}

std::string window_library_versions() {
  int major = 0, minor = 0, revision = 0;
  glfwGetVersion(&major, &minor, &revision);
  return "GLFW " + std::to_string(major) + "." + std::to_string(minor) + "." +
         std::to_string(revision) + ", Dear ImGui " + IMGUI_VERSION;
}

}  // namespace sketchbone::viewer
