#pragma once

#include <cstddef>

#include "mapping/link_poses.h"
#include "mapping/linker.h"
#include "mapping/map_store.h"
#include "mapping/pruner.h"
#include "policy/gnm_model.h"

namespace gnm::app {

// Building a map from recorded traversals with the model: prune the redundant nodes, then link
// places the traversals share and pose those links. `gnm map prune` and `gnm map link` run one
// step each; the mission benchmark runs both on every map it teaches.

struct PruneOutcome {
  PruneReport report;
  std::size_t nodes_before = 0, nodes_after = 0;
  bool saved = false;
};

// Prunes the map in `store` (open for writing unless `dry_run`) and saves it where nodes went.
PruneOutcome pruneMap(MapStore& store, GnmModel& model, const PrunerOptions& options, bool dry_run,
                      const Pruner::Progress& progress = {});

struct LinkRequest {
  LinkerOptions options;
  // Link only under the model's threshold: no second opinion from the images' shared view.
  bool model_only = false;
  bool dry_run = false;
  // Compute and keep every node's embedding, not only the ones the linker asked for (a map
  // about to be navigated: relocalisation asks for all of them).
  bool all_embeddings = false;
};

struct LinkOutcome {
  LinkReport report;
  LinkPoseReport posed;               // links between traversals given a relative pose
  std::size_t across_traversals = 0;  // of the added links
  bool saved = false;
};

// Links the map in `store` and poses every link between traversals that has no pose yet
// (earlier links too); saves what changed unless `dry_run`.
LinkOutcome linkMap(MapStore& store, GnmModel& model, const LinkRequest& request,
                    const Linker::Progress& progress = {});

}  // namespace gnm::app
