// Provenance of a run: git state of the experiment's repository, build and machine facts.
#include "host/run/files/provenance.hpp"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <vector>

#include <elf.h>
#include <fcntl.h>
#include <link.h>
#include <poll.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Core>
#include <fmt/format.h>

#include "colearn/version.hpp"
#include "host/build_info.hpp"

extern char** environ;

namespace colearn::host::run {

namespace fs = std::filesystem;

namespace {

struct CommandResult {
  int exit_code = -1;
  std::string out;
};

/// Runs `argv` (found on PATH) with `input` on stdin, capturing stdout (stderr discarded).
/// exit_code -1 if it could not be started.
CommandResult run_command(const std::vector<std::string>& argv, const std::string& input = "") {
  CommandResult result;
  int out_pipe[2], in_pipe[2];
  if (::pipe2(out_pipe, O_CLOEXEC) != 0) return result;
  if (::pipe2(in_pipe, O_CLOEXEC) != 0) {
    ::close(out_pipe[0]);
    ::close(out_pipe[1]);
    return result;
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, in_pipe[0], STDIN_FILENO);
  posix_spawn_file_actions_adddup2(&actions, out_pipe[1], STDOUT_FILENO);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
  std::vector<std::string> args = argv;
  std::vector<char*> raw;
  for (std::string& a : args) raw.push_back(a.data());
  raw.push_back(nullptr);
  // Status queries must not take the index lock (a sweep runs several at once).
  std::vector<std::string> env_text{"GIT_OPTIONAL_LOCKS=0", "LC_ALL=C"};
  for (char** e = environ; *e; ++e)
    if (std::strncmp(*e, "GIT_OPTIONAL_LOCKS=", 19) != 0 && std::strncmp(*e, "LC_ALL=", 7) != 0) env_text.push_back(*e);
  std::vector<char*> env;
  for (std::string& e : env_text) env.push_back(e.data());
  env.push_back(nullptr);
  pid_t pid = 0;
  const int rc = ::posix_spawnp(&pid, raw[0], &actions, nullptr, raw.data(), env.data());
  posix_spawn_file_actions_destroy(&actions);
  ::close(in_pipe[0]);
  ::close(out_pipe[1]);
  if (rc != 0) {
    ::close(in_pipe[1]);
    ::close(out_pipe[0]);
    return result;
  }
  // Feed stdin and drain stdout together, so neither side blocks on a full pipe.
  std::size_t written = 0;
  if (input.empty()) {
    ::close(in_pipe[1]);
    in_pipe[1] = -1;
  }
  char buffer[65536];
  bool out_open = true;
  while (out_open) {
    pollfd fds[2] = {{out_pipe[0], POLLIN, 0}, {in_pipe[1], POLLOUT, 0}};
    const int n = ::poll(fds, in_pipe[1] >= 0 ? 2 : 1, -1);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) break;
    if (in_pipe[1] >= 0 && (fds[1].revents & (POLLOUT | POLLERR | POLLHUP))) {
      const ssize_t w = ::write(in_pipe[1], input.data() + written, input.size() - written);
      if (w > 0) written += static_cast<std::size_t>(w);
      if (w < 0 || written == input.size()) {
        ::close(in_pipe[1]);
        in_pipe[1] = -1;
      }
    }
    if (fds[0].revents & (POLLIN | POLLHUP | POLLERR)) {
      const ssize_t r = ::read(out_pipe[0], buffer, sizeof buffer);
      if (r > 0) result.out.append(buffer, static_cast<std::size_t>(r));
      else if (r == 0 || errno != EINTR) out_open = false;
    }
  }
  if (in_pipe[1] >= 0) ::close(in_pipe[1]);
  ::close(out_pipe[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

std::string trimmed(std::string text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r' || text.back() == ' ')) text.pop_back();
  return text;
}

nlohmann::json repository_of(const fs::path& folder) {
  const std::string dir = folder.string();
  const CommandResult root = run_command({"git", "-C", dir, "rev-parse", "--show-toplevel"});
  if (root.exit_code != 0) return nullptr;
  nlohmann::json j;
  j["root"] = trimmed(root.out);
  const CommandResult head = run_command({"git", "-C", dir, "rev-parse", "--verify", "-q", "HEAD"});
  j["commit"] = head.exit_code == 0 ? nlohmann::json(trimmed(head.out)) : nlohmann::json(nullptr);
  const CommandResult status = run_command({"git", "-C", dir, "status", "--porcelain"});
  std::size_t changed = 0, untracked = 0;
  std::size_t start = 0;
  while (start < status.out.size()) {
    const std::size_t end = status.out.find('\n', start);
    const std::string line = status.out.substr(start, end == std::string::npos ? std::string::npos : end - start);
    if (line.rfind("??", 0) == 0) ++untracked;
    else if (!line.empty()) ++changed;
    if (end == std::string::npos) break;
    start = end + 1;
  }
  j["dirty"] = changed > 0 || untracked > 0;
  j["changed_files"] = changed;
  j["untracked_files"] = untracked;
  if (changed > 0 && head.exit_code == 0) {
    const CommandResult diff = run_command({"git", "-C", dir, "diff", "HEAD", "--binary"});
    const CommandResult hash = run_command({"git", "-C", dir, "hash-object", "--stdin"}, diff.out);
    j["diff_hash"] = diff.exit_code == 0 && hash.exit_code == 0 ? nlohmann::json(trimmed(hash.out))
                                                                : nlohmann::json(nullptr);
  } else {
    j["diff_hash"] = nullptr;
  }
  return j;
}

int find_build_id(dl_phdr_info* info, size_t, void* data) {
  // The first object is the executable itself.
  auto* out = static_cast<std::string*>(data);
  for (int i = 0; i < info->dlpi_phnum; ++i) {
    const ElfW(Phdr)& ph = info->dlpi_phdr[i];
    if (ph.p_type != PT_NOTE) continue;
    const char* at = reinterpret_cast<const char*>(info->dlpi_addr + ph.p_vaddr);
    const char* end = at + ph.p_memsz;
    while (at + sizeof(ElfW(Nhdr)) <= end) {
      const auto* note = reinterpret_cast<const ElfW(Nhdr)*>(at);
      const char* name = at + sizeof(ElfW(Nhdr));
      const char* desc = name + ((note->n_namesz + 3) & ~3u);
      if (note->n_type == NT_GNU_BUILD_ID && note->n_namesz == 4 && std::memcmp(name, "GNU", 4) == 0) {
        for (unsigned k = 0; k < note->n_descsz; ++k)
          *out += fmt::format("{:02x}", static_cast<unsigned char>(desc[k]));
        return 1;
      }
      at = desc + ((note->n_descsz + 3) & ~3u);
    }
  }
  return 1;
}

}  // namespace

nlohmann::json experiment_repository(const std::string& file) {
  static std::mutex mutex;
  static std::map<std::string, nlohmann::json> cache;
  std::error_code ec;
  fs::path folder = fs::absolute(file, ec).parent_path();
  if (ec || folder.empty()) return nullptr;
  const std::lock_guard<std::mutex> lock(mutex);
  const auto it = cache.find(folder.string());
  if (it != cache.end()) return it->second;
  return cache[folder.string()] = repository_of(folder);
}

std::string executable_build_id() {
  static const std::string id = [] {
    std::string out;
    ::dl_iterate_phdr(&find_build_id, &out);
    return out;
  }();
  return id;
}

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) != 0) continue;
    const std::size_t colon = line.find(':');
    if (colon == std::string::npos) continue;
    std::string model = line.substr(colon + 1);
    while (!model.empty() && model.front() == ' ') model.erase(model.begin());
    return model;
  }
  return "";
}

nlohmann::json build_provenance() {
  nlohmann::json j;
  j["colearn"] = {{"version", framework_version()},
                  {"build_id", executable_build_id()},
                  {"source_commit", COLEARN_SOURCE_COMMIT},
                  {"source_dirty", COLEARN_SOURCE_DIRTY != 0}};
  j["compiler"] = {{"id", COLEARN_COMPILER},
                   {"flags", COLEARN_CXX_FLAGS},
                   {"target", COLEARN_TARGET},  // what -march/-mtune resolved to ("march=znver3 mtune=znver3")
                   {"build_type", COLEARN_BUILD_TYPE}};
  // The vector instructions Eigen was compiled for: they fix the order of its reductions.
  j["eigen_simd"] = Eigen::SimdInstructionSetsInUse();
  j["cpu"] = {{"model", cpu_model()}};
  return j;
}

}  // namespace colearn::host::run
