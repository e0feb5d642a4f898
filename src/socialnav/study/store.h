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
// deployment's samples with it). The file (open modes, format checks,
// transactions) is a SqliteDatabase (storage/sqlite_database.h), as the
// driving store's is, and the two stores share one API: Count, Ids, Has,
// Put, Get, GetAt. The file uses a rollback journal, so opening read-only
// never writes.
#pragma once

#include <cstddef>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "socialnav/study/deployments.h"
#include "socialnav/study/format.h"
#include "storage/sqlite_database.h"

namespace hindsight::socialnav::study {

/// The format name in a social-navigation store's meta table.
inline constexpr const char* kSocialNavStoreFormat = "hindsight.socialnav-store/1";

/// A connection to a social-navigation store. Not thread-safe (one per
/// thread; many read-only connections may share a file). Move-only.
class SocialNavStore {
 public:
  /// The open modes of storage/sqlite_database.h: kReadOnly (the file must
  /// exist and be a store; nothing is ever written), kReadWrite (must exist),
  /// kCreate (create the file when missing or empty, else open it
  /// read-write), kImmutable (read-only without locks; nothing may write it
  /// meanwhile).
  using Mode = OpenMode;

  /// Opens the store at `path` (SqliteDatabase::Open). Throws IoError when
  /// the file is missing (all modes but kCreate) or cannot be opened or
  /// created, InvalidInput "<path>: not a hindsight socialnav store (<why>)"
  /// when it is not SQLite, has no meta table or 'format' row, the row is
  /// NULL or another format (e.g. a driving store, 'hindsight.store/1');
  /// InvalidInput when a newer hindsight wrote it (deployment_format,
  /// user_version) and "<path>: corrupt store (...)" when it is truncated.
  static SocialNavStore Open(const std::filesystem::path& path, Mode mode);

  SocialNavStore(SocialNavStore&&) noexcept;
  SocialNavStore& operator=(SocialNavStore&&) noexcept;
  ~SocialNavStore();

  /// The path as given to Open (for messages).
  const std::string& path() const;

  /// Number of deployments.
  std::size_t Count() const;
  /// Deployment ids in insertion order.
  std::vector<std::string> Ids() const;
  /// True when a deployment with this id is stored.
  bool Has(const std::string& id) const;
  /// The planner spec of the store's deployments; nullopt while it is empty
  /// of any (nothing was ever put).
  std::optional<std::string> Planner() const;
  /// Throws InvalidInput "<path>: holds deployments of planner "<stored>",
  /// not "<planner_spec>": ..." when the store holds another planner's
  /// deployments (Put's planner rule, checked before anything is deployed);
  /// an empty store takes any planner.
  void CheckPlanner(const std::string& planner_spec) const;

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
  /// The deployment at `ordinal` in Ids order; InvalidInput when ordinal >=
  /// Count().
  SocialNavDeployment GetAt(std::size_t ordinal) const;
  /// Every deployment in insertion order.
  std::vector<SocialNavDeployment> GetAll() const;
  /// The deployments `ids` names, in that order (every one when `ids` is
  /// empty); a case may be named without its "case-" prefix ("nominal").
  /// Throws InvalidInput "<path>: no deployment "<id>" (known: "a", "b", ...
  /// (<n> deployments))" for an id it does not hold.
  std::vector<SocialNavDeployment> GetSome(const std::vector<std::string>& ids) const;

 private:
  struct Impl;
  explicit SocialNavStore(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// What a run of `setups` finds in a store it resumes: the deployments
/// already stored from the same setups, kept, and the setups still to deploy.
struct StoredSetups {
  /// Indices into the setups, in order, of those to deploy: not stored, or
  /// every one when replacing.
  std::vector<std::size_t> todo;
  /// One per setup: the stored deployment of a kept setup, default for those
  /// in `todo`.
  std::vector<SocialNavDeployment> kept;
};

/// Which of `setups` `store` holds already (Put's duplicate rule, checked
/// before anything is deployed): a stored deployment of the same setup (seed,
/// `num_samples`: IsDeploymentOfSetup) is kept, one of the same id from other
/// options is refused with InvalidInput "<path>: already holds deployment
/// "<id>" (and <n> more of this run) simulated with other options ...",
/// unless `replace`, which deploys every setup again.
StoredSetups FindStoredSetups(const SocialNavStore& store,
                              const std::vector<DeploymentSetup>& setups, int num_samples,
                              bool replace);

}  // namespace hindsight::socialnav::study
