// The workflow runner: a small scheduler of child processes (one stage of one case each), the
// skip rules, and the manifest, written after every change so that it always describes the disk.
#include "fdem/workflows/workflow_run.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sched.h>
#include <spdlog/spdlog.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <thread>

#include "fdem/common/error.hpp"
#include "fdem/common/files.hpp"
#include "fdem/common/units.hpp"
#include "fdem/solver/checkpoint.hpp"

extern char** environ;

namespace fdem::workflows {
namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

const std::vector<std::string>& requiredOutputs(Stage s) {
  static const std::vector<std::string> mesh{"mesh.msh", "mesh_report.json"};
  static const std::vector<std::string> solve{"frames.pvd", "run.json"};
  static const std::vector<std::string> post{"report.json"};
  return s == Stage::Mesh ? mesh : s == Stage::Solve ? solve : post;
}

namespace {
// A text field of a manifest entry; a hand-edited manifest may hold anything, and what is not a
// string vouches for nothing.
std::string textField(const json& entry, const char* key) {
  if (!entry.is_object()) return {};
  const auto it = entry.find(key);
  return it != entry.end() && it->is_string() ? it->get<std::string>() : std::string();
}
}  // namespace

bool stageUpToDate(const json& previous, const std::string& input_hash, bool outputs_exist) {
  if (!outputs_exist) return false;
  const std::string status = textField(previous, "status");
  return (status == "done" || status == "skipped") &&
         textField(previous, "input_hash") == input_hash;
}

namespace {

volatile std::sig_atomic_t g_stop_signal = 0;
extern "C" void onStopSignal(int signal_number) {
  g_stop_signal = signal_number;
}

std::string utcNow() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return text;
}

double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// The cores this process may use, and no more than OMP_NUM_THREADS when that is set: a caller
// that limits the threads (a test harness running several tests at once, a batch job) limits
// the study too, or its solves would oversubscribe the machine.
int availableCores() {
  int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) == 0) cores = std::max(1, CPU_COUNT(&set));
  if (const char* limit = std::getenv("OMP_NUM_THREADS")) {
    const int threads = std::atoi(limit);
    if (threads > 0) cores = std::min(cores, threads);
  }
  return cores;
}

std::string selfExecutable() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw InternalError("cannot find the fdem executable (/proc/self/exe): " + ec.message());
  return self.string();
}

void removeAll(const fs::path& p) {
  std::error_code ec;
  fs::remove_all(p, ec);
  if (ec) throw InternalError(fmt::format("cannot remove {}: {}", p.string(), ec.message()));
}

bool allExist(const fs::path& dir, Stage s) {
  std::error_code ec;
  for (const std::string& f : requiredOutputs(s))
    if (!fs::is_regular_file(dir / f, ec)) return false;
  return true;
}

// The last line of a log that says what went wrong: the last error line, else the last line.
std::string lastErrorLine(const fs::path& log) {
  std::ifstream in(log);
  std::string line, last, last_error;
  while (std::getline(in, line)) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    last = line;
    if (line.find("error:") != std::string::npos || line.find("[error]") != std::string::npos)
      last_error = line;
  }
  std::string line_found = last_error.empty() ? last : last_error;
  // The stage's logger prefix says nothing the manifest does not.
  for (const char* prefix : {"[fdem] error: ", "[fdem] "})
    if (line_found.rfind(prefix, 0) == 0) {
      line_found.erase(0, std::strlen(prefix));
      break;
    }
  return line_found;
}

// The solver's latest progress ("42% t = 3.1 us ...") from the end of its log.
std::string latestProgress(const fs::path& log) {
  std::ifstream in(log, std::ios::binary | std::ios::ate);
  if (!in) return {};
  const std::streamoff size = in.tellg();
  const std::streamoff start = std::max<std::streamoff>(0, size - 4096);
  in.seekg(start);
  std::string tail(static_cast<std::size_t>(size - start), '\0');
  in.read(tail.data(), static_cast<std::streamsize>(tail.size()));
  const std::size_t t = tail.rfind("% t = ");
  if (t == std::string::npos) return {};
  std::size_t begin = tail.rfind(' ', t);
  begin = begin == std::string::npos ? 0 : begin + 1;
  std::size_t end = tail.find(" step", t);
  if (end == std::string::npos) end = tail.find('\n', t);
  return tail.substr(begin, end == std::string::npos ? std::string::npos : end - begin);
}

// Files of a stage directory for the manifest, relative to DIR; frames are counted, not listed.
json outputsOf(const fs::path& out, const fs::path& dir) {
  json files = json::array();
  std::size_t frames = 0;
  std::vector<std::string> names;
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
    if (!e.is_regular_file()) continue;
    const std::string name = e.path().filename().string();
    if (name.rfind("frame_", 0) == 0 && e.path().extension() == ".vtu") {
      ++frames;
    } else {
      names.push_back(name);
    }
  }
  std::sort(names.begin(), names.end());
  for (const std::string& n : names) files.push_back((fs::relative(dir, out) / n).string());
  json j = {{"dir", fs::relative(dir, out).string()}, {"files", files}};
  if (frames > 0) j["frame_files"] = frames;
  return j;
}

struct CaseState {
  const Case* spec = nullptr;
  std::size_t number = 0;  // 1-based, for progress lines
  fs::path dir;
  YAML::Node scene;
  json entry;            // its manifest entry
  std::size_t next = 0;  // the stage to look at next
  pid_t pid = -1;        // the running stage's process
  Clock::time_point started;
  std::string hash;      // the running stage's input hash
  std::string progress;  // the last progress printed
  bool finished = false;
  bool failed = false;
};

class Runner {
 public:
  Runner(const Workflow& w, const WorkflowRunOptions& o) : w_(w), o_(o), out_(o.out) {}

  int run();

 private:
  std::size_t stageCount() const { return static_cast<std::size_t>(w_.stop_after) + 1; }
  fs::path partialDir(const CaseState& c, Stage s) const {
    // append() rather than operator+ on temporaries: GCC 12 warns falsely (-Wrestrict).
    std::string name(".");
    name.append(stageDirectory(s)).append(".partial");
    return c.dir / name;
  }
  fs::path finalDir(const CaseState& c, Stage s) const { return c.dir / stageDirectory(s); }
  std::string tag(const CaseState& c) const {
    return fmt::format("[{}/{} {}]", c.number, cases_.size(), c.spec->name);
  }

  void prepare();
  void loadPreviousManifest();
  void advance(CaseState& c);
  std::string inputHash(const CaseState& c, Stage s) const;
  void launch(CaseState& c, Stage s, const std::string& hash);
  // The resume point ({time, steps}) of the case's solve that was cut short, with its outputs
  // moved to the partial directory; null when there is none to resume (then it is redone).
  json prepareResume(CaseState& c, const std::string& hash);
  void onExit(CaseState& c, int wait_status);
  void fail(CaseState& c, Stage s, const std::string& error, int exit_code);
  void interruptAll(int signal_number);
  void writeManifest();
  void printOverall();
  void printHeartbeat();

  const Workflow& w_;
  WorkflowRunOptions o_;
  fs::path out_;
  std::string binary_;
  int threads_ = 1;
  std::map<std::string, json> previous_;  // case name -> its entry in the last manifest
  std::vector<CaseState> cases_;
  std::string started_at_;
  Clock::time_point t0_ = Clock::now();
  std::size_t ran_ = 0, skipped_ = 0, failed_stages_ = 0;
  bool interrupted_ = false;
};

void Runner::loadPreviousManifest() {
  const fs::path file = out_ / "manifest.json";
  std::error_code ec;
  if (!fs::exists(file, ec)) return;
  json previous;
  try {
    previous = json::parse(readFileBytes(file));
  } catch (const json::exception& e) {
    if (o_.force) {
      spdlog::warn("{} is not valid JSON ({}); --force: starting afresh", file.string(), e.what());
      return;
    }
    throw InputError(file.string(), fmt::format("is not valid JSON ({}); remove it or run with "
                                                "--force to start afresh",
                                                e.what()));
  }
  if (!previous.is_object() || !previous.contains("cases") || !previous["cases"].is_array())
    throw InputError(file.string(), "is not an fdem workflow manifest (no cases list)");
  for (const json& c : previous["cases"]) {
    if (!c.is_object() || !c.contains("name") || !c["name"].is_string()) continue;
    json entry = c;
    if (entry.contains("stages") && entry["stages"].is_object()) {
      json stages = json::object();
      for (const Stage s : kAllStages) {  // what is not a stage entry is dropped
        const std::string name(stageName(s));
        if (entry["stages"].contains(name) && entry["stages"][name].is_object())
          stages[name] = entry["stages"][name];
      }
      entry["stages"] = stages;
    }
    // A stage that was running when the last run died is not done: say so.
    if (entry.contains("stages") && entry["stages"].is_object())
      for (auto& [name, stage] : entry["stages"].items())
        if (textField(stage, "status") == "running") {
          stage["status"] = "interrupted";
          stage["error"] = "the run that started it ended before it finished";
        }
    previous_[c["name"].get<std::string>()] = entry;
  }
  std::size_t dropped = 0;
  for (const auto& kept : previous_) {
    // kept.first, not a structured binding: clang before 16 cannot capture one in a lambda, and
    // the fuzz build (tests/fuzz) compiles this file with Debian's clang 14.
    const std::string& name = kept.first;
    const bool current = std::any_of(w_.cases.begin(), w_.cases.end(),
                                     [&](const Case& c) { return c.name == name; });
    if (!current) ++dropped;
  }
  if (dropped > 0)
    spdlog::info(
        "{} case(s) of the last manifest are not in this workflow; their directories "
        "are left as they are",
        dropped);
}

void Runner::prepare() {
  std::error_code ec;
  loadPreviousManifest();
  started_at_ = utcNow();
  for (std::size_t i = 0; i < w_.cases.size(); ++i) {
    CaseState c;
    c.spec = &w_.cases[i];
    c.number = i + 1;
    c.dir = out_ / c.spec->name;
    c.scene = caseSceneTree(w_, *c.spec);
    fs::create_directories(c.dir / "logs");
    // The stages read the case's scene from its directory; rewritten only when it changed.
    const std::string text = caseSceneYaml(c.scene);
    const fs::path scene_file = c.dir / "scene.yaml";
    if (!fs::is_regular_file(scene_file, ec) || readFileBytes(scene_file) != text)
      writeFileAtomically(scene_file, text);
    const auto it = previous_.find(c.spec->name);
    c.entry = it != previous_.end() ? it->second : json::object();
    c.entry["name"] = c.spec->name;
    c.entry["dir"] = c.spec->name;
    c.entry["scene"] = (fs::path(c.spec->name) / "scene.yaml").string();
    json params = json::object();
    for (const Assignment& a : c.spec->assignments) {
      json p = {{"text", a.text}};
      if (a.numeric_value) p["value"] = *a.numeric_value;
      params[a.path.text] = p;
    }
    c.entry["parameters"] = params;
    if (!c.entry.contains("stages") || !c.entry["stages"].is_object())
      c.entry["stages"] = json::object();
    c.entry["status"] = "pending";
    cases_.push_back(std::move(c));
  }
}

std::string Runner::inputHash(const CaseState& c, Stage s) const {
  switch (s) {
    case Stage::Mesh:
      return meshInputHash(c.scene);
    case Stage::Solve:
      return solveInputHash(c.scene,
                            sha256Hex(readFileBytes(finalDir(c, Stage::Mesh) / "mesh.msh")));
    case Stage::Post:
      return postInputHash(c.scene,
                           sha256Hex(readFileBytes(finalDir(c, Stage::Solve) / "run.json")));
  }
  return {};
}

// Runs the case's stages up to the first one that needs a process (and starts it), skipping the
// stages that are up to date.
void Runner::advance(CaseState& c) {
  c.entry["status"] = "running";
  c.started = Clock::now();
  while (c.next < stageCount()) {
    const Stage s = kAllStages[c.next];
    const std::string name(stageName(s));
    const std::string hash = inputHash(c, s);
    const bool forced = o_.force || (o_.from && s >= *o_.from);
    const json previous = c.entry["stages"].value(name, json::object());
    if (!forced && stageUpToDate(previous, hash, allExist(finalDir(c, s), s))) {
      c.entry["stages"][name]["status"] = "skipped";
      ++skipped_;
      spdlog::info("{} {}: skipped (inputs unchanged)", tag(c), name);
      ++c.next;
      continue;
    }
    launch(c, s, hash);
    return;
  }
  c.finished = true;
  c.entry["status"] = "done";
}

void Runner::launch(CaseState& c, Stage s, const std::string& hash) {
  const std::string name(stageName(s));
  // The later stages this run does not reach were made from other inputs now.
  for (std::size_t k = stageCount(); k < std::size(kAllStages); ++k) {
    const std::string later(stageName(kAllStages[k]));
    json& e = c.entry["stages"];
    if (e.contains(later) && textField(e[later], "status") != "outdated") {
      e[later]["status"] = "outdated";
      e[later]["error"] = "made before the " + name + " stage was re-run";
    }
  }
  const fs::path partial = partialDir(c, s);
  const bool forced = o_.force || (o_.from && s >= *o_.from);
  const json resumed = s == Stage::Solve && !forced ? prepareResume(c, hash) : json();
  if (resumed.is_null()) removeAll(partial);
  removeAll(finalDir(c, s));  // outputs of other inputs: the manifest no longer vouches for them
  removeAll(c.dir / (std::string(stageDirectory(s)) + ".failed"));

  std::vector<std::string> args{binary_};
  const std::string partial_name = partial.filename().string();
  if (s == Stage::Mesh) {
    args.insert(args.end(), {"mesh", "scene.yaml", "--out", partial_name});
  } else if (s == Stage::Solve) {
    args.insert(args.end(), {"solve", "scene.yaml", "--mesh", "mesh/mesh.msh",
                             resumed.is_null() ? "--out" : "--restart", partial_name, "--threads",
                             std::to_string(threads_)});
    // 3D runs have no checkpoints yet, and `fdem solve` refuses the option for them
    // (docs/output.md "3D results"); their post stage fails with its message.
    const YAML::Node geometry = c.scene["geometry"];
    const bool three_d =
        geometry && geometry["dimension"] && geometry["dimension"].as<std::string>("") == "3d";
    if (!three_d) args.insert(args.end(), {"--checkpoint-every", o_.checkpoint_every});
  } else {
    args.insert(args.end(), {"post", "results", "--out", partial_name});
  }
  const fs::path log = c.dir / "logs" / (name + ".log");

  // Everything the child needs is built before fork: after it only async-signal-safe calls.
  std::vector<std::string> env;
  for (char** e = environ; *e != nullptr; ++e)
    if (std::strncmp(*e, "OMP_NUM_THREADS=", 16) != 0) env.emplace_back(*e);
  env.push_back("OMP_NUM_THREADS=" + std::to_string(threads_));
  std::vector<char*> argv, envp;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  for (std::string& e : env) envp.push_back(e.data());
  envp.push_back(nullptr);
  const std::string dir = c.dir.string();
  const int log_fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (log_fd < 0)
    throw InternalError(fmt::format("cannot write {}: {}", log.string(), std::strerror(errno)));
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(log_fd);
    throw InternalError(fmt::format("cannot start a stage process: {}", std::strerror(errno)));
  }
  if (pid == 0) {
    // A stage must not outlive its runner: a killed `fdem run` would leave it writing into a
    // directory the next run removes.
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(127);
    ::dup2(log_fd, STDOUT_FILENO);
    ::dup2(log_fd, STDERR_FILENO);
    const int null_fd = ::open("/dev/null", O_RDONLY);
    if (null_fd >= 0) ::dup2(null_fd, STDIN_FILENO);
    if (::chdir(dir.c_str()) != 0) ::_exit(127);
    ::execve(argv[0], argv.data(), envp.data());
    const char message[] = "fdem run: cannot execute the fdem binary\n";
    [[maybe_unused]] const auto written = ::write(STDERR_FILENO, message, sizeof message - 1);
    ::_exit(127);
  }
  ::close(log_fd);
  c.pid = pid;
  c.started = Clock::now();
  c.hash = hash;
  c.progress.clear();
  c.entry["stages"][name] = {{"status", "running"},
                             {"input_hash", c.hash},
                             {"started", utcNow()},
                             {"fdem_version", FDEM_VERSION},
                             {"log", (fs::path(c.spec->name) / "logs" / (name + ".log")).string()}};
  if (!resumed.is_null()) c.entry["stages"][name]["resumed_from"] = resumed;
  spdlog::info("{} {}: running", tag(c), name);
  writeManifest();
}

json Runner::prepareResume(CaseState& c, const std::string& hash) {
  // Where a solve cut short left its outputs: in .results.partial when its runner was killed
  // (the entry still says running, or interrupted), in results.failed when a signal stopped the
  // runner (failed, "interrupted (signal N)"). A solve that failed of itself is redone: its
  // checkpoint would lead to the same failure.
  const json previous = c.entry["stages"].value("solve", json::object());
  const std::string status = textField(previous, "status");
  const fs::path partial = partialDir(c, Stage::Solve);
  const fs::path failed = c.dir / (std::string(stageDirectory(Stage::Solve)) + ".failed");
  std::error_code ec;
  fs::path source;
  if ((status == "running" || status == "interrupted") && fs::is_directory(partial, ec))
    source = partial;
  else if (status == "failed" && textField(previous, "error").rfind("interrupted", 0) == 0 &&
           fs::is_directory(failed, ec))
    source = failed;
  if (source.empty() || textField(previous, "input_hash") != hash) return json();
  const fs::path file = source / solver::kCheckpointFileName;
  if (!fs::is_regular_file(file, ec)) return json();
  try {
    // The same scene and mesh files by their hashes, and the same fdem: otherwise the run would
    // not be bitwise the one it continues, and it is redone.
    const solver::CheckpointInfo info = solver::readCheckpointInfo(file);
    if (info.identity.fdem_version != FDEM_VERSION ||
        info.identity.scene_sha256 != sha256Hex(readFileBytes(c.dir / "scene.yaml")) ||
        info.identity.mesh_sha256 !=
            sha256Hex(readFileBytes(finalDir(c, Stage::Mesh) / "mesh.msh"))) {
      spdlog::info("{} solve: its checkpoint is of another scene, mesh or fdem: solving again",
                   tag(c));
      return json();
    }
    if (source != partial) {
      removeAll(partial);
      fs::rename(source, partial);
    }
    spdlog::info("{} solve: resuming from its checkpoint at t = {} (step {})", tag(c),
                 formatQuantity(info.time, dim::kTime), info.steps);
    return json{{"time", info.time}, {"steps", info.steps}};
  } catch (const InputError& e) {
    spdlog::info("{} solve: its checkpoint cannot be used ({}): solving again", tag(c), e.what());
    return json();
  }
}

void Runner::fail(CaseState& c, Stage s, const std::string& error, int exit_code) {
  const std::string name(stageName(s));
  json& e = c.entry["stages"][name];
  e["status"] = "failed";
  e["error"] = error;
  e["exit_code"] = exit_code;
  e["wall_seconds"] = secondsSince(c.started);
  e["finished"] = utcNow();
  const fs::path partial = partialDir(c, s);
  std::error_code ec;
  if (fs::exists(partial, ec)) {
    // Kept for inspection (a stopped solve keeps its frames), under a name no stage reads.
    const fs::path kept = c.dir / (std::string(stageDirectory(s)) + ".failed");
    fs::rename(partial, kept, ec);
    if (!ec) e["failed_outputs"] = fs::relative(kept, out_).string();
  }
  const std::string kept_note =
      e.contains("failed_outputs")
          ? fmt::format(" (its outputs are kept in {})", e["failed_outputs"].get<std::string>())
          : std::string();
  // The later stages' outputs were made from what this stage no longer has (its final outputs
  // went when it started): a report beside results.failed/ would describe results that are gone.
  for (std::size_t k = static_cast<std::size_t>(s) + 1; k < std::size(kAllStages); ++k) {
    const Stage later = kAllStages[k];
    removeAll(finalDir(c, later));
    removeAll(c.dir / (std::string(stageDirectory(later)) + ".failed"));
    removeAll(partialDir(c, later));
    json& stages = c.entry["stages"];
    const std::string later_name(stageName(later));
    if (k < stageCount() || stages.contains(later_name))
      stages[later_name] = {
          {"status", "not_run"},
          {"error", "the " + name + " stage failed; outputs made before removed"}};
  }
  c.failed = c.finished = true;
  c.entry["status"] = "failed";
  ++failed_stages_;
  spdlog::error("{} {}: failed{}: {}", tag(c), name, kept_note, error);
}

void Runner::onExit(CaseState& c, int wait_status) {
  const Stage s = kAllStages[c.next];
  const std::string name(stageName(s));
  c.pid = -1;
  const fs::path log = c.dir / "logs" / (name + ".log");
  if (WIFSIGNALED(wait_status)) {
    fail(c, s,
         fmt::format("killed by signal {} ({}); log {}", WTERMSIG(wait_status),
                     strsignal(WTERMSIG(wait_status)), log.string()),
         128 + WTERMSIG(wait_status));
    return;
  }
  const int code = WIFEXITED(wait_status) ? WEXITSTATUS(wait_status) : -1;
  const fs::path partial = partialDir(c, s);
  if (code != 0) {
    fail(c, s, fmt::format("exit code {}: {}", code, lastErrorLine(log)), code);
    return;
  }
  if (!allExist(partial, s)) {
    std::string missing;
    for (const std::string& f : requiredOutputs(s))
      if (!fs::is_regular_file(partial / f)) missing += (missing.empty() ? "" : ", ") + f;
    fail(c, s, fmt::format("exit code 0 but {} not written; log {}", missing, log.string()), 0);
    return;
  }
  const fs::path final_dir = finalDir(c, s);
  removeAll(final_dir);
  std::error_code ec;
  fs::rename(partial, final_dir, ec);
  if (ec)
    throw InternalError(fmt::format("cannot move {} to {}: {}", partial.string(),
                                    final_dir.string(), ec.message()));
  const double wall = secondsSince(c.started);
  json& e = c.entry["stages"][name];
  e["status"] = "done";
  e["wall_seconds"] = wall;
  e["finished"] = utcNow();
  e["exit_code"] = 0;
  e["outputs"] = outputsOf(out_, final_dir);
  e["output_sha256"] =
      sha256Hex(readFileBytes(final_dir / requiredOutputs(s).front()));  // mesh.msh, frames.pvd,
                                                                         // report.json
  e.erase("error");
  ++ran_;
  spdlog::info("{} {}: done in {:.1f} s", tag(c), name, wall);
  ++c.next;
  advance(c);
  writeManifest();
}

void Runner::interruptAll(int signal_number) {
  for (CaseState& c : cases_) {
    if (c.pid <= 0) continue;
    ::kill(c.pid, SIGTERM);
  }
  for (CaseState& c : cases_) {
    if (c.pid <= 0) continue;
    int status = 0;
    ::waitpid(c.pid, &status, 0);
    c.pid = -1;
    fail(c, kAllStages[c.next], fmt::format("interrupted (signal {})", signal_number),
         128 + signal_number);
  }
  writeManifest();
}

void Runner::writeManifest() {
  json cases = json::array();
  std::size_t done = 0, failed = 0;
  for (const CaseState& c : cases_) {
    cases.push_back(c.entry);
    done += c.finished && !c.failed;
    failed += c.failed;
  }
  json overrides = json::array();
  for (const Assignment& a : w_.overrides)
    overrides.push_back({{"path", a.path.text}, {"text", a.text}});
  json sweep_params = json::array();
  for (const SweepParameter& p : w_.sweep) sweep_params.push_back(p.path.text);
  const bool all_finished = done + failed == cases_.size();
  const json manifest = {
      {"format", 1},
      {"fdem_version", FDEM_VERSION},
      {"workflow",
       {{"file", fs::absolute(w_.file).lexically_normal().string()},
        {"name", w_.name},
        {"sha256", sha256Hex(readFileBytes(w_.file))}}},
      {"scene", w_.scene_file.empty()
                    ? json("inline")
                    : json(fs::absolute(w_.scene_file).lexically_normal().string())},
      {"overrides", overrides},
      {"sweep",
       {{"combine", w_.combine == Combine::Zip ? "zip" : "product"}, {"parameters", sweep_params}}},
      {"stop_after", std::string(stageName(w_.stop_after))},
      {"started", started_at_},
      {"updated", utcNow()},
      {"status", interrupted_    ? "interrupted"
                 : !all_finished ? "running"
                 : failed > 0    ? "failed"
                                 : "done"},
      {"cases_done", done},
      {"cases_failed", failed},
      {"cases", cases}};
  writeFileAtomically(out_ / "manifest.json", manifest.dump(2) + "\n");
}

void Runner::printOverall() {
  const std::size_t total = cases_.size() * stageCount();
  std::size_t running = 0;
  for (const CaseState& c : cases_) running += c.pid > 0;
  spdlog::info(
      "overall: {}/{} stages finished ({} run, {} skipped, {} failed), {} running, {:.1f} s",
      ran_ + skipped_ + failed_stages_, total, ran_, skipped_, failed_stages_, running,
      secondsSince(t0_));
}

void Runner::printHeartbeat() {
  for (CaseState& c : cases_) {
    if (c.pid <= 0) continue;
    const Stage s = kAllStages[c.next];
    const std::string p = latestProgress(c.dir / "logs" / (std::string(stageName(s)) + ".log"));
    if (p.empty() || p == c.progress) continue;
    c.progress = p;
    spdlog::info("{} {}: {} ({:.0f} s)", tag(c), stageName(s), p, secondsSince(c.started));
  }
}

int Runner::run() {
  binary_ = o_.fdem_binary.empty() ? selfExecutable() : o_.fdem_binary;
  std::error_code ec;
  fs::create_directories(out_, ec);
  if (ec)
    throw InputError(out_.string(),
                     fmt::format("cannot create the output directory: {}", ec.message()));
  // Two runners on one directory would remove each other's stage outputs.
  const int lock_fd = ::open((out_ / ".fdem-run.lock").c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (lock_fd < 0 || ::flock(lock_fd, LOCK_EX | LOCK_NB) != 0) {
    if (lock_fd >= 0) ::close(lock_fd);
    throw InputError(out_.string(),
                     "is in use by another `fdem run` (wait for it, or use "
                     "another --out)");
  }
  // From here a signal only sets a flag: the loop below stops the stages, writes the manifest
  // (status `interrupted`) and releases the lock, so the next run knows what was cut short.
  struct sigaction action {};
  action.sa_handler = onStopSignal;
  sigemptyset(&action.sa_mask);
  struct sigaction old_int {
  }, old_term{};
  g_stop_signal = 0;
  sigaction(SIGINT, &action, &old_int);
  sigaction(SIGTERM, &action, &old_term);
  prepare();
  const std::size_t jobs = std::max<std::size_t>(1, std::min<std::size_t>(o_.jobs, cases_.size()));
  threads_ = w_.solve_threads > 0 ? w_.solve_threads
                                  : std::max(1, availableCores() / static_cast<int>(jobs));
  spdlog::info("workflow '{}': {} case(s), stages mesh..{}, {} job(s), {} thread(s) each, in {}",
               w_.name, cases_.size(), stageName(w_.stop_after), jobs, threads_, out_.string());

  writeManifest();
  std::size_t next_case = 0;
  auto last_heartbeat = Clock::now();
  int result = -1;
  while (result < 0) {
    if (g_stop_signal != 0) {
      const int sig = g_stop_signal;
      spdlog::error("interrupted by signal {}: stopping the running stages", sig);
      interrupted_ = true;
      interruptAll(sig);
      result = 128 + sig;
      break;
    }
    std::size_t running = 0;
    for (const CaseState& c : cases_) running += c.pid > 0;
    while (running < jobs && next_case < cases_.size()) {
      CaseState& c = cases_[next_case++];
      try {
        advance(c);
      } catch (const InputError& e) {  // an upstream output unreadable
        fail(c, kAllStages[c.next], e.what(), -1);
      }
      if (c.pid > 0) ++running;
      printOverall();
      writeManifest();
    }
    if (running == 0 && next_case == cases_.size()) break;
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, WNOHANG);
    if (pid > 0) {
      for (CaseState& c : cases_) {
        if (c.pid != pid) continue;
        try {
          onExit(c, status);
        } catch (const InputError& e) {
          fail(c, kAllStages[c.next], e.what(), -1);
          writeManifest();
        }
        printOverall();
      }
      continue;
    }
    if (pid < 0 && errno != EINTR && errno != ECHILD)
      throw InternalError(fmt::format("waiting for the stages: {}", std::strerror(errno)));
    if (secondsSince(last_heartbeat) > 5.0) {
      printHeartbeat();
      last_heartbeat = Clock::now();
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  sigaction(SIGINT, &old_int, nullptr);
  sigaction(SIGTERM, &old_term, nullptr);
  writeManifest();
  ::close(lock_fd);

  std::size_t failed = 0, done = 0;
  for (const CaseState& c : cases_) {
    done += c.finished && !c.failed;
    if (!c.failed) continue;
    ++failed;
    for (const auto& [stage, e] : c.entry["stages"].items())
      if (textField(e, "status") == "failed")
        spdlog::error("case {} failed at {}: {}", c.spec->name, stage, textField(e, "error"));
  }
  spdlog::info("{} of {} case(s) done, {} failed{}; manifest {}", done, cases_.size(), failed,
               done + failed < cases_.size()
                   ? fmt::format(", {} not started", cases_.size() - done - failed)
                   : std::string(),
               (out_ / "manifest.json").string());
  if (result >= 0) return result;
  return failed > 0 ? kExitSomeCasesFailed : kExitSuccess;
}

}  // namespace

int runWorkflow(const Workflow& workflow, const WorkflowRunOptions& options) {
  if (options.from && *options.from > workflow.stop_after)
    throw InputError(InputLocation{workflow.file, "stages.stop_after", 0, 0},
                     std::string(stageName(workflow.stop_after)),
                     fmt::format("a workflow that reaches the {} stage (--from {})",
                                 stageName(*options.from), stageName(*options.from)));
  if (options.jobs < 1)
    throw InputError("--jobs", fmt::format("got {}, expected a number of jobs >= 1", options.jobs));
  Runner runner(workflow, options);
  return runner.run();
}

}  // namespace fdem::workflows
