#include "nodes/dds/shm_cleanup.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <map>
#include <optional>
#include <set>

namespace corvus::dds {

namespace {

bool starts_with(std::string_view s, std::string_view p) {
  return s.substr(0, p.size()) == p;
}
bool ends_with(std::string_view s, std::string_view p) {
  return s.size() >= p.size() && s.substr(s.size() - p.size()) == p;
}

std::vector<std::string> list_directory(const std::string& directory) {
  std::vector<std::string> out;
  DIR* d = ::opendir(directory.c_str());
  if (d == nullptr) return out;
  while (const dirent* e = ::readdir(d)) {
    const std::string_view name(e->d_name);
    if (name != "." && name != "..") out.emplace_back(name);
  }
  ::closedir(d);
  std::sort(out.begin(), out.end());
  return out;
}

// A Fast DDS shared-memory object and the files that belong to it.
struct ShmObject {
  std::string key;  // main file name, e.g. "fastrtps_port7411"
  bool has_main = false;
  std::vector<std::string> locks;    // "<key>_el", "<key>_sl"
  std::optional<std::string> mutex;  // "sem.<key>_mutex"

  std::vector<std::string> files() const {
    std::vector<std::string> f;
    if (has_main) f.push_back(key);
    if (mutex) f.push_back(*mutex);
    f.insert(f.end(), locks.begin(), locks.end());  // lock files last
    return f;
  }
};

std::map<std::string, ShmObject> group(const std::vector<std::string>& names) {
  std::map<std::string, ShmObject> objects;
  for (const std::string& name : names) {
    std::string_view n(name);
    if (starts_with(n, "sem.") && ends_with(n, "_mutex")) {
      const std::string key(n.substr(4, n.size() - 4 - 6));
      objects[key].key = key;
      objects[key].mutex = name;
    } else if (ends_with(n, "_el") || ends_with(n, "_sl")) {
      const std::string key(n.substr(0, n.size() - 3));
      objects[key].key = key;
      objects[key].locks.push_back(name);
    } else {
      objects[name].key = name;
      objects[name].has_main = true;
    }
  }
  return objects;
}

// Names of files under `directory` that some process maps or holds open.
struct ProcUsage {
  std::set<std::string> used;
  std::vector<long> pids;           // every running process
  std::vector<long> uninspectable;  // processes whose maps or fds could not be read
};

ProcUsage scan_proc(const std::string& directory) {
  ProcUsage usage;
  const std::string prefix = directory + "/";
  auto record = [&](std::string_view path) {
    if (!starts_with(path, prefix)) return;
    const std::string_view name = path.substr(prefix.size());
    // An unlinked file: a new file of the same name is a different object.
    if (ends_with(name, " (deleted)")) return;
    usage.used.emplace(name);
  };
  for (const std::string& pid : list_directory("/proc")) {
    if (pid.empty() || !std::all_of(pid.begin(), pid.end(), ::isdigit)) continue;
    const long pid_value = std::stol(pid);
    usage.pids.push_back(pid_value);
    const std::string base = "/proc/" + pid;
    {
      errno = 0;
      std::ifstream maps(base + "/maps");
      if (!maps) {
        if (errno == EACCES || errno == EPERM) usage.uninspectable.push_back(pid_value);
      } else {
        std::string line;
        while (std::getline(maps, line)) {
          if (const auto pos = line.find(prefix); pos != std::string::npos) {
            record(std::string_view(line).substr(pos));
          }
        }
      }
    }
    const std::string fd_dir = base + "/fd";
    DIR* d = ::opendir(fd_dir.c_str());
    if (d == nullptr) {
      if ((errno == EACCES || errno == EPERM) &&
          (usage.uninspectable.empty() || usage.uninspectable.back() != pid_value)) {
        usage.uninspectable.push_back(pid_value);
      }
      continue;
    }
    while (const dirent* e = ::readdir(d)) {
      if (e->d_name[0] == '.') continue;
      char target[4096];
      const std::string link = fd_dir + "/" + e->d_name;
      const ssize_t n = ::readlink(link.c_str(), target, sizeof(target) - 1);
      if (n > 0) record(std::string_view(target, static_cast<std::size_t>(n)));
    }
    ::closedir(d);
  }
  return usage;
}

// The owner's process id modulo 2^16, from a data-sharing pool name
// "fast_datasharing_<guid prefix>_<entity id>": Fast DDS 2.x GUID prefixes are vendor (2 bytes),
// host (2), process id (2, little-endian low bits), random (2), participant id (4).
std::optional<long> owner_pid16(std::string_view key) {
  constexpr std::string_view prefix = "fast_datasharing_";
  if (!starts_with(key, prefix)) return std::nullopt;
  std::string_view rest = key.substr(prefix.size());
  std::vector<long> bytes;
  while (!rest.empty() && bytes.size() < 6) {
    const auto dot = rest.find_first_of("._");
    const std::string_view tok = rest.substr(0, dot);
    char* end = nullptr;
    const std::string t(tok);
    const long v = std::strtol(t.c_str(), &end, 16);
    if (t.empty() || end != t.c_str() + t.size() || v < 0 || v > 255) return std::nullopt;
    bytes.push_back(v);
    if (dot == std::string_view::npos) break;
    rest = rest.substr(dot + 1);
  }
  if (bytes.size() < 6) return std::nullopt;
  return bytes[4] | (bytes[5] << 8);
}

// Exclusive, non-blocking flocks on an object's lock files, held until destruction.
class HeldLocks {
 public:
  ~HeldLocks() {
    for (int fd : fds_) ::close(fd);
  }
  std::vector<int> fds_;
};

enum class LockResult { acquired, held_by_other, error };

LockResult lock_all(const std::string& dir, const std::vector<std::string>& locks, HeldLocks& held,
                    std::string& error) {
  for (const std::string& l : locks) {
    const std::string path = dir + "/" + l;
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW);
    if (fd < 0) {
      if (errno == ENOENT) continue;  // removed meanwhile
      error = path + ": " + std::strerror(errno);
      return LockResult::error;
    }
    held.fds_.push_back(fd);
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      if (errno == EWOULDBLOCK) return LockResult::held_by_other;
      error = path + ": flock: " + std::strerror(errno);
      return LockResult::error;
    }
  }
  return LockResult::acquired;
}

}  // namespace

bool is_fastdds_shm_file(std::string_view name) {
  return starts_with(name, "fastrtps_") || starts_with(name, "sem.fastrtps_") ||
         starts_with(name, "fast_datasharing_") || starts_with(name, "sem.fast_datasharing_");
}

bool is_fastdds_segment_file(std::string_view name) {
  constexpr std::string_view prefix = "fastrtps_";
  if (!starts_with(name, prefix)) return false;
  std::string_view rest = name.substr(prefix.size());
  if (ends_with(rest, "_el") || ends_with(rest, "_sl")) rest.remove_suffix(3);
  return rest.size() == 16 && std::all_of(rest.begin(), rest.end(), [](char c) {
           return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f');
         });
}

std::vector<std::string> list_fastdds_shm_files(const std::string& directory) {
  std::vector<std::string> out;
  for (std::string& n : list_directory(directory)) {
    if (is_fastdds_shm_file(n)) out.push_back(std::move(n));
  }
  return out;
}

std::vector<std::uint32_t> shm_ports_of_domain(int domain_id, int max_participants) {
  // RTPS default port mapping: PB + DG * domain + offset + PG * participant, with PB 7400, DG 250,
  // PG 2, offsets d1 = 10 (metatraffic unicast) and d3 = 11 (user unicast).
  std::vector<std::uint32_t> ports;
  const auto base = static_cast<std::uint32_t>(7400 + 250 * domain_id);
  for (int p = 0; p < max_participants; ++p) {
    ports.push_back(base + 10 + 2 * static_cast<std::uint32_t>(p));
    ports.push_back(base + 11 + 2 * static_cast<std::uint32_t>(p));
  }
  return ports;
}

std::set<std::string> shm_port_file_names(int domain_id) {
  std::set<std::string> names;
  if (domain_id < 0) return names;
  // Every participant id of the domain: the respawns' ids too (from 32 up, nodes/launch).
  for (const std::uint32_t port : shm_ports_of_domain(domain_id, kMaxParticipantsPerDomain)) {
    const std::string base = "fastrtps_port" + std::to_string(port);
    names.insert(base);
    names.insert(base + "_el");
    names.insert(base + "_sl");
    names.insert("sem." + base + "_mutex");
  }
  return names;
}

ShmCleanupReport clean_stale_shm_files(const ShmCleanupOptions& options) {
  ShmCleanupReport report;
  const std::string& dir = options.directory;
  auto objects = group(list_fastdds_shm_files(dir));

  std::optional<ProcUsage> usage;  // scanned on first need
  const std::time_t now = std::time(nullptr);

  auto selected = [&](const ShmObject& o) {
    if (!options.select) return true;
    if (o.has_main) return options.select(o.key);
    for (const std::string& f : o.files()) {
      if (options.select(f)) return true;
    }
    return false;
  };
  auto remove_files = [&](const ShmObject& o) {
    for (const std::string& f : o.files()) {
      if (options.dry_run) {
        report.removed.push_back(f);
        continue;
      }
      const std::string path = dir + "/" + f;
      if (::unlink(path.c_str()) == 0) {
        report.removed.push_back(f);
      } else if (errno != ENOENT) {
        report.errors.push_back(path + ": unlink: " + std::strerror(errno));
      }
    }
  };

  for (auto& [key, o] : objects) {
    if (!selected(o)) continue;

    // Rule 1: lock files decide.
    if (!o.locks.empty()) {
      HeldLocks held;
      std::string error;
      switch (lock_all(dir, o.locks, held, error)) {
        case LockResult::held_by_other:
          report.in_use.push_back(key);
          break;
        case LockResult::error:
          report.errors.push_back(error);
          break;
        case LockResult::acquired:
          remove_files(o);
          break;  // still holding the locks
      }
      continue;
    }

    // Rule 3: an orphan port mutex.
    if (!o.has_main) {
      struct stat st {};
      const std::string path = dir + "/" + o.files().front();
      if (::stat(path.c_str(), &st) != 0) continue;
      if (now - st.st_mtime >= options.orphan_grace.count()) {
        remove_files(o);
      } else {
        report.unknown.push_back(key);
      }
      continue;
    }

    // Rule 2: no lock file; in use iff some process maps it or holds it open.
    if (!usage) usage = scan_proc(dir);
    bool used = false;
    for (const std::string& f : o.files()) used = used || usage->used.count(f) > 0;
    if (used) {
      report.in_use.push_back(key);
      continue;
    }
    bool decided = options.no_other_participants || usage->uninspectable.empty();
    if (!decided) {
      if (const auto pid16 = owner_pid16(key)) {
        // 2b, a data-sharing pool: undecided only while a process that could be its owner
        // cannot be inspected.
        decided = std::none_of(usage->uninspectable.begin(), usage->uninspectable.end(),
                               [&](long pid) { return (pid & 0xFFFF) == *pid16; });
      } else {
        // 2a, a port or segment without its lock file: its owner released it (the owner holds
        // the lock for as long as it uses the object); only a creation in progress is younger.
        struct stat st {};
        const std::string path = dir + "/" + key;
        decided =
            ::stat(path.c_str(), &st) == 0 && now - st.st_mtime >= options.orphan_grace.count();
      }
    }
    if (decided) {
      remove_files(o);
    } else {
      report.unknown.push_back(key);
    }
  }
  return report;
}

}  // namespace corvus::dds
