#include "app/map_building.h"

#include "mapping/node_embeddings.h"
#include "mapping/node_images.h"
#include "policy/link_pose.h"
#include "policy/view_place_check.h"

namespace gnm::app {

PruneOutcome pruneMap(MapStore& store, GnmModel& model, const PrunerOptions& options, bool dry_run,
                      const Pruner::Progress& progress) {
  TopoMap map = store.load();
  PruneOutcome out;
  out.nodes_before = map.nodeCount();
  NodeImages images(store.dir());
  out.report = Pruner(model, images, options).prune(map, progress);
  out.nodes_after = map.nodeCount();
  out.saved = !dry_run && !out.report.removed.empty();
  if (out.saved) {
    store.save(map);
    store.setModel(model.name());
  }
  return out;
}

LinkOutcome linkMap(MapStore& store, GnmModel& model, const LinkRequest& request,
                    const Linker::Progress& progress) {
  TopoMap map = store.load();
  NodeImages images(store.dir());
  NodeEmbeddings embeddings(model, map, images);
  embeddings.preload(store.loadEmbeddings(model.name()));
  const auto cameras = traversalCameras(store);
  ParallaxLinkPose poser(images, cameras);
  ViewPlaceCheck place(request.model_only ? std::map<int, CameraConfig>{} : cameras, {}, &poser);
  LinkOutcome out;
  out.report = Linker(model, images, request.options, &place).link(map, embeddings, progress);
  // Where each link between traversals puts the other node (the taught path continues across
  // it through that pose); links made before, without one, get one too.
  out.posed = poseLinks(map, poser);
  for (const auto& e : out.report.added)
    out.across_traversals += map.node(e.from).traversal != map.node(e.to).traversal ? 1 : 0;
  if (request.dry_run) return out;
  if (request.all_embeddings) embeddings.computeAll();
  if (request.all_embeddings || out.report.embeddings_computed)
    store.saveEmbeddings(model.name(), embeddings.all());
  out.saved = !out.report.added.empty() || out.posed.posed > 0;
  if (out.saved) {
    store.save(map);
    store.setModel(model.name());
  }
  return out;
}

}  // namespace gnm::app
