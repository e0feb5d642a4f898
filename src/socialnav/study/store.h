// The social-navigation store: many `hindsight.socialnav/1` deployments in one
// SQLite file (`hindsight.socialnav-store/1`), in the conventions of the
// driving store (driving/io/store.h).
//
// Schema:
//   meta(key TEXT PRIMARY KEY, value TEXT)
//       format = 'hindsight.socialnav-store/1',
//       deployment_format = 'hindsight.socialnav/1',
//       planner = the planner spec of every deployment (set by the first Put)
//   deployments(ordinal INTEGER PRIMARY KEY, id TEXT NOT NULL UNIQUE,
//               kind TEXT NOT NULL, json TEXT NOT NULL)
//       one row per deployment: its id, kind ("case" / "random" / "real") and
//       its document (DeploymentToJson, one line); `ordinal` orders the rows by
//       insertion.
// One store holds the deployments of one planner (scoring redraws every
// deployment's samples with it). The file uses a rollback journal, so opening
// read-only never writes.
#pragma once

#include <cstddef>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "driving/io/store.h"
#include "socialnav/study/format.h"

namespace hindsight::socialnav::study {

/// The format name in a social-navigation store's meta table.
inline constexpr const char* kSocialNavStoreFormat = "hindsight.socialnav-store/1";

/// A connection to a social-navigation store. Not thread-safe (one per
/// thread; many read-only connections may share a file). Move-only.
class SocialNavStore {
 public:
  /// The driving store's open modes: kReadOnly (the file must exist and be a
  /// store; nothing is ever written), kReadWrite (must exist), kCreate (create
  /// the file when missing or empty, else open it read-write).
  using Mode = DeploymentStore::Mode;

  /// Opens the store at `path`. Throws IoError when the file is missing
  /// (kReadOnly, kReadWrite) or cannot be opened or created, InvalidInput
  /// "<path>: not a hindsight socialnav store (<why>)" when it is not SQLite,
  /// has no meta table or 'format' row, or has another format (e.g. a driving
  /// store, 'hindsight.store/1').
  static SocialNavStore Open(const std::filesystem::path& path, Mode mode);

  SocialNavStore(SocialNavStore&&) noexcept;
  SocialNavStore& operator=(SocialNavStore&&) noexcept;
  ~SocialNavStore();

  /// The path as given to Open (for messages).
  const std::string& path() const;

  /// Number of deployments.
  std::size_t size() const;
  /// Deployment ids in insertion order.
  std::vector<std::string> Ids() const;
  /// True when a deployment with this id is stored.
  bool Has(const std::string& id) const;
  /// The planner spec of the store's deployments; nullopt while it is empty
  /// of any (nothing was ever put).
  std::optional<std::string> Planner() const;

  /// Stores the deployments in one transaction (all land or none). Each must
  /// pass ValidateDeployment and have the store's planner spec (the first Put
  /// into a fresh store sets it). An id already stored, or repeated in
  /// `deployments`, is an InvalidInput unless `replace`, which swaps the
  /// stored document in place (it keeps its position in Ids). Throws IoError
  /// on a read-only store or a SQLite failure.
  void Put(std::span<const SocialNavDeployment> deployments, bool replace = false);

  /// The deployment with this id, parsed and validated (source = the store's
  /// path). Throws InvalidInput when there is none or its document breaks a
  /// rule, IoError on a SQLite failure.
  SocialNavDeployment Get(const std::string& id) const;
  /// Its document as stored (one line of JSON).
  std::string GetJson(const std::string& id) const;
  /// Every deployment in insertion order.
  std::vector<SocialNavDeployment> GetAll() const;

 private:
  struct Impl;
  explicit SocialNavStore(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace hindsight::socialnav::study
