// The deployment store: many scenes of hindsight.deployment/1 in one SQLite
// file (`hindsight.store/1`), read back fast for scoring.
//
// Schema (one row per scene / lane / agent / replan / prediction; arrays are
// BLOBs of little-endian float64 in row-major order with their shape in
// integer columns, masks BLOBs of bytes 0/1):
//   meta(key TEXT PRIMARY KEY, value TEXT)    format = 'hindsight.store/1',
//                                             deployment_format = 'hindsight.deployment/1'
//   scenes(scene INTEGER PRIMARY KEY, id TEXT UNIQUE, dt_s REAL, seed INTEGER,
//          reward_name TEXT)                  `scene` orders scenes by insertion
//   reward_params(scene, idx, name TEXT, value REAL)
//   lanes(scene, idx, id, width_m, left, right, successors TEXT (JSON array),
//         speed_limit_mps REAL NULL, num_points, centerline BLOB [num_points, 2])
//   agents(scene, idx, id, type, length_m, width_m, is_ego, num_rows,
//          rows BLOB [num_rows, 4], observed BLOB [num_rows] bytes)
//   replans(scene, idx, step, num_candidates, horizon, executed,
//           candidates BLOB [K, H, 4], num_predicted_rewards NULL | n,
//           predicted_rewards BLOB [n] NULL)
//   predictions(scene, replan, idx, agent (index into agents), num_modes,
//               horizon, probs BLOB [num_modes], modes BLOB [num_modes, H, 2])
//   scene_info(scene, idx, name, number REAL NULL, text NULL)   closed_loop, provenance
//   scene_digest(scene PRIMARY KEY, digest INTEGER)  a 64-bit hash of every
//                                             field, written with the scene (Check)
// Child tables are keyed (scene, idx, ...) and ordered by idx.
//
// The file (open modes, format checks, transactions) is a SqliteDatabase
// (storage/sqlite_database.h): a rollback journal (not WAL), so opening
// read-only never creates or modifies a file; readers run concurrently.
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "driving/log/deployment.h"
#include "storage/sqlite_database.h"

namespace hindsight {

/// The format name in a store's meta table.
inline constexpr const char* kStoreFormat = "hindsight.store/1";

/// What DeploymentStore::Check found.
struct StoreCheck {
  std::size_t scenes = 0;             ///< scenes in the store
  std::size_t verified = 0;           ///< of them, read back equal to the digest stored with them
  std::size_t without_digest = 0;     ///< stored before digests existed: validated only
  std::vector<std::string> problems;  ///< one line each; empty when the store is intact
};

/// A connection to a deployment store. Not thread-safe: give each thread its
/// own (opening is cheap); many read-only connections may read the same file
/// at once. Move-only.
class DeploymentStore {
 public:
  /// The open modes of storage/sqlite_database.h: kReadOnly (the file must
  /// exist and be a store; nothing is ever written), kReadWrite, kCreate
  /// (create the file when missing or empty), kImmutable (read-only, no
  /// locks: many processes on a shared file system; nothing may write it
  /// meanwhile).
  using Mode = OpenMode;

  /// Opens the store at `path` (SqliteDatabase::Open). Throws IoError when
  /// the file is missing (all modes but kCreate) or cannot be opened,
  /// InvalidInput with "<path>: not a hindsight store (<why>)" when it is not
  /// SQLite, lacks the meta row, the row is NULL or of another format, and
  /// "<path>: corrupt store (<why>)" when it is truncated. kCreate without a folder to create it
  /// in, or in a folder it may not write, is an IoError naming the folder; a store it was to create
  /// and could not (a full disk) leaves no file behind.
  static DeploymentStore Open(const std::filesystem::path& path, Mode mode);

  DeploymentStore(DeploymentStore&&) noexcept;
  DeploymentStore& operator=(DeploymentStore&&) noexcept;
  ~DeploymentStore();

  /// The path as given to Open, used in messages.
  const std::string& path() const;

  // The stores' shared API (socialnav/study/store.h has the same names):
  // Count, Ids, Has, Put, Get, GetAt.

  /// Number of scenes.
  std::size_t Count() const;
  /// Scene ids in insertion order.
  std::vector<std::string> Ids() const;
  /// The scoring cost of each scene in Ids order: candidates x steps
  /// summed over its replans, times its non-ego agents (the reward
  /// evaluations `score` makes), from the row counts alone (no scene is read).
  std::vector<double> Costs() const;
  /// True when a scene with this id is stored.
  bool Has(const std::string& id) const;

  /// Stores one scene in one transaction: the whole scene lands or nothing
  /// does. Validates it first (ValidateScene, source = the store path).
  /// An id already stored is an InvalidInput unless `replace`, which swaps the
  /// scene in place (it keeps its position in Ids). Throws IoError on a
  /// read-only store or a SQLite failure.
  void Put(const Deployment& d, bool replace = false);
  /// Put unless a scene with this id is stored already, decided inside
  /// the write transaction: two writers racing on one id both succeed, one
  /// adding the scene and the other skipping it (a resumed import next to a
  /// running one). Returns whether this call added it.
  bool PutIfAbsent(const Deployment& d);

  /// Reads the scene with this id, validated. Throws InvalidInput when there
  /// is none or its content breaks a rule (corrupt store), IoError on a SQLite
  /// failure.
  Deployment Get(const std::string& id) const;
  /// Reads the scene at `ordinal` in Ids order; InvalidInput when
  /// ordinal >= Count().
  Deployment GetAt(std::size_t ordinal) const;

  /// Checks the whole store: SQLite's integrity_check, rows that belong to
  /// no scene, and every scene read back, re-validated and compared with the
  /// digest of all its fields written with it (scenes stored by a
  /// hindsight before digests existed are validated only: StoreCheck::verified
  /// counts the others). A broken scene is a problem listed, not an
  /// exception; `scene_done` is called after each scene (progress).
  StoreCheck Check(const std::function<void()>& scene_done = {}) const;

 private:
  struct Impl;
  explicit DeploymentStore(std::unique_ptr<Impl> impl);
  bool Write(const Deployment& d, bool replace, bool skip_if_stored);
  std::unique_ptr<Impl> impl_;
};

}  // namespace hindsight
