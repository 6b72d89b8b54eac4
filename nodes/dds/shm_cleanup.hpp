// Removal of the shared-memory files a killed Fast DDS participant leaves in /dev/shm.
//
// Fast DDS 2.9 files (observed on this system, and matched by `fastdds shm clean`):
//   fastrtps_port<N>, fastrtps_port<N>_el / _sl, sem.fastrtps_port<N>_mutex   a listening port
//   fastrtps_<16 hex>, fastrtps_<16 hex>_el / _sl                            a transport segment
//   fast_datasharing_<guid prefix>_<entity id>                             a data-sharing pool
//
// THE RULE (a file of a live process is never removed):
//   1. A port or segment with a lock file (_el, _sl) is stale iff none of its lock files is
//      flock()ed: a live owner always holds a lock on it. This is Fast DDS's own test (`fastdds shm
//      clean`). The lock is taken exclusively before the files are unlinked and held until they
//      are gone, so a participant cannot start using the object in between.
//   2. An object without a lock file is in use iff some process maps it or holds it open (per
//      /proc/<pid>/maps and /proc/<pid>/fd). When every process can be inspected (or the caller
//      asserts `no_other_participants`), an object no process uses is stale. Otherwise some
//      process (another user's, or one the sandbox hides, such as a container's pid 1) might use
//      it unseen, and:
//        a. a port or segment whose lock file is gone is stale once older than `orphan_grace`:
//           its owner holds the lock for as long as it uses it, so only an object being created
//           right now lacks one while in use;
//        b. a data-sharing pool is stale unless a process that cannot be inspected could be its
//           owner: the pool's name carries its owner's GUID prefix, whose bytes 4-5 are the low
//           16 bits of the owner's process id.
//      Otherwise it is kept and reported as unknown.
//   3. A port mutex (sem.fastrtps_port<N>_mutex) whose port file is gone is stale once older than
//      `orphan_grace`: Fast DDS opens it only briefly, around creating or opening the port.
// `select` restricts the clean-up to some names (e.g. the files of one test run, or the ports of
// one domain), so a caller only ever touches what it owns.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

namespace corvus::dds {

/// Whether `name` (a file name, no directory) is a Fast DDS shared-memory file.
bool is_fastdds_shm_file(std::string_view name);

/// Whether `name` is a transport segment's file: fastrtps_<16 hex digits>, or its _el / _sl lock.
bool is_fastdds_segment_file(std::string_view name);

/// The Fast DDS files in `directory`, sorted.
std::vector<std::string> list_fastdds_shm_files(const std::string& directory = "/dev/shm");

/// The SHM port numbers of a domain's participants (user and metatraffic unicast ports of
/// participant ids 0 .. max_participants-1, RTPS default port mapping).
std::vector<std::uint32_t> shm_ports_of_domain(int domain_id, int max_participants = 32);

/// Participant ids 0..119 (Fast DDS's limit with the default port mapping): their ports stay
/// inside the domain's 250-port range, so they never name another domain's.
inline constexpr int kMaxParticipantsPerDomain = 120;

/// The file names of the ports of every participant id of a domain: the port, its lock files and
/// its mutex (empty for a domain < 0).
std::set<std::string> shm_port_file_names(int domain_id);

struct ShmCleanupOptions {
  std::string directory = "/dev/shm";
  bool dry_run = false;                ///< report what would be removed, remove nothing
  bool no_other_participants = false;  ///< see rule 2
  std::chrono::seconds orphan_grace{10};
  /// Considers only files whose name this accepts (empty: every Fast DDS file). An object is
  /// considered when its main file (or, for an orphan, any of its files) is accepted.
  std::function<bool(std::string_view name)> select;
};

struct ShmCleanupReport {
  std::vector<std::string> removed;  ///< file names removed (or that would be, in a dry run)
  std::vector<std::string> in_use;   ///< objects kept because a live process holds them
  std::vector<std::string> unknown;  ///< objects kept because liveness could not be decided
  std::vector<std::string> errors;   ///< one line each
};

ShmCleanupReport clean_stale_shm_files(const ShmCleanupOptions& options = {});

}  // namespace corvus::dds
