#include "mapping/planner.h"

#include <ompl/base/PlannerData.h>
#include <ompl/base/PlannerDataGraph.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/SE2StateSpace.h>

#include <boost/graph/dijkstra_shortest_paths.hpp>
#include <boost/graph/dijkstra_shortest_paths_no_color_map.hpp>
#include <boost/property_map/property_map.hpp>
#include <limits>
#include <stdexcept>
#include <string>
#include <unordered_map>

#include "core/errors.h"

namespace ob = ompl::base;

namespace gnm {
namespace {

// Odometry is metres from where a traversal began; the bounds only have to contain it (the
// planner never samples the space).
constexpr double kSpaceBound = 1e7;

// A PlannerData edge that remembers what kind of map edge it stands for, which model scored it
// (an index into the planner's model names) and its pose, so a planned path reports them.
class MapPlannerEdge : public ob::PlannerDataEdge {
 public:
  MapPlannerEdge(EdgeKind kind, int model, std::optional<EdgePose> pose)
      : kind_(kind), model_(model), pose_(pose) {}
  ob::PlannerDataEdge* clone() const override { return new MapPlannerEdge(*this); }
  EdgeKind kind() const { return kind_; }
  int model() const { return model_; }
  const std::optional<EdgePose>& pose() const { return pose_; }

 private:
  EdgeKind kind_;
  int model_;
  std::optional<EdgePose> pose_;
};

struct ReachedGoal {};

// Stops Dijkstra once the goal is settled: its distance is final then.
class StopAtGoal : public boost::default_dijkstra_visitor {
 public:
  explicit StopAtGoal(std::size_t goal) : goal_(goal) {}
  template <typename Graph>
  void examine_vertex(std::size_t u, const Graph&) const {
    if (u == goal_) throw ReachedGoal{};
  }

 private:
  std::size_t goal_;
};

struct CostLess {
  bool operator()(const ob::Cost& a, const ob::Cost& b) const { return a.value() < b.value(); }
};
struct CostPlus {
  ob::Cost operator()(const ob::Cost& a, const ob::Cost& b) const {
    return ob::Cost(a.value() + b.value());
  }
};

}  // namespace

struct Planner::Impl {
  std::shared_ptr<ob::SE2StateSpace> space = std::make_shared<ob::SE2StateSpace>();
  ob::SpaceInformationPtr si;
  std::unique_ptr<ob::PlannerData> data;
  std::unordered_map<NodeId, ob::State*> states;
  std::unordered_map<NodeId, unsigned int> index_of;
  std::vector<NodeId> id_at;
  std::vector<std::string> models;
  std::unordered_map<std::string, int> model_index;

  Impl() {
    ob::RealVectorBounds bounds(2);
    bounds.setLow(-kSpaceBound);
    bounds.setHigh(kSpaceBound);
    space->setBounds(bounds);
    si = std::make_shared<ob::SpaceInformation>(space);
    data = std::make_unique<ob::PlannerData>(si);
  }
  ~Impl() {
    data.reset();  // vertices point at our states: drop them first
    for (auto& [id, s] : states) si->freeState(s);
  }

  int modelId(const std::string& name) {
    auto it = model_index.find(name);
    if (it != model_index.end()) return it->second;
    models.push_back(name);
    return model_index[name] = static_cast<int>(models.size()) - 1;
  }

  unsigned int index(NodeId id) const {
    const auto it = index_of.find(id);
    if (it == index_of.end())
      throw InputError("no node " + std::to_string(id) + " in the planning graph");
    return it->second;
  }

  void addNode(const MapNode& node) {
    if (index_of.count(node.id))
      throw std::invalid_argument("Planner: node " + std::to_string(node.id) + " added twice");
    ob::State* s = si->allocState();
    auto* se2 = s->as<ob::SE2StateSpace::StateType>();
    const Pose2 pose = node.odometry.value_or(Pose2());
    se2->setXY(pose.x(), pose.y());
    se2->setYaw(pose.yaw());
    states[node.id] = s;
    const unsigned int i = data->addVertex(ob::PlannerDataVertex(s));
    index_of[node.id] = i;
    if (id_at.size() <= i) id_at.resize(i + 1);
    id_at[i] = node.id;
  }

  void setEdge(const MapEdge& e) {
    const unsigned int a = index(e.from), b = index(e.to);
    const ob::Cost cost(e.distance);
    if (data->edgeExists(a, b)) {
      data->setEdgeWeight(a, b, cost);
      auto& stored = static_cast<MapPlannerEdge&>(data->getEdge(a, b));
      stored = MapPlannerEdge(e.kind, modelId(e.model), e.pose);
      return;
    }
    data->addEdge(a, b, MapPlannerEdge(e.kind, modelId(e.model), e.pose), cost);
  }

  // Dijkstra from `source`; stops early when `goal` is settled (goal = -1: never).
  void dijkstra(std::size_t source, std::size_t goal, std::vector<std::size_t>& pred,
                std::vector<ob::Cost>& dist) const {
    const ob::PlannerData::Graph::Type& g = data->toBoostGraph();
    const std::size_t n = boost::num_vertices(g);
    pred.resize(n);
    dist.assign(n, ob::Cost(std::numeric_limits<double>::infinity()));
    // vecS vertex descriptors are the indices themselves; use them directly rather than the
    // stored vertex_index property, which PlannerData does not renumber on removal.
    boost::typed_identity_property_map<std::size_t> identity;
    try {
      boost::dijkstra_shortest_paths_no_color_map(
          g, source,
          boost::predecessor_map(boost::make_iterator_property_map(pred.begin(), identity))
              .distance_map(boost::make_iterator_property_map(dist.begin(), identity))
              .weight_map(boost::get(boost::edge_weight, g))
              .vertex_index_map(identity)
              .distance_compare(CostLess())
              .distance_combine(CostPlus())
              .distance_inf(ob::Cost(std::numeric_limits<double>::infinity()))
              .distance_zero(ob::Cost(0.0))
              .visitor(StopAtGoal(goal)));
    } catch (const ReachedGoal&) {
    }
  }
};

Planner::Planner(const TopoMap& map) : impl_(std::make_unique<Impl>()) {
  impl_->id_at.reserve(map.nodeCount());
  impl_->index_of.reserve(map.nodeCount());
  impl_->states.reserve(map.nodeCount());
  for (const auto& [id, node] : map.nodes()) impl_->addNode(node);
  for (const auto& [key, e] : map.edges()) impl_->setEdge(e);
}

Planner::~Planner() = default;

std::optional<PlannedPath> Planner::plan(NodeId from, NodeId to) const {
  const std::size_t s = impl_->index(from), t = impl_->index(to);
  PlannedPath path;
  if (s == t) {
    path.nodes = {from};
    return path;
  }
  std::vector<std::size_t> pred;
  std::vector<ob::Cost> dist;
  impl_->dijkstra(s, t, pred, dist);
  if (!(dist[t].value() < std::numeric_limits<double>::infinity())) return std::nullopt;
  std::vector<std::size_t> chain{t};
  while (chain.back() != s) chain.push_back(pred[chain.back()]);
  for (auto it = chain.rbegin(); it != chain.rend(); ++it) path.nodes.push_back(impl_->id_at[*it]);
  for (std::size_t i = chain.size() - 1; i > 0; --i) {
    const unsigned a = static_cast<unsigned>(chain[i]), b = static_cast<unsigned>(chain[i - 1]);
    ob::Cost w;
    impl_->data->getEdgeWeight(a, b, &w);
    const auto& stored = static_cast<const MapPlannerEdge&>(
        static_cast<const ob::PlannerData&>(*impl_->data).getEdge(a, b));
    path.edges.push_back(MapEdge{impl_->id_at[a], impl_->id_at[b], w.value(), stored.kind(),
                                 impl_->models[stored.model()], stored.pose()});
  }
  path.cost = dist[t].value();
  return path;
}

std::vector<std::pair<NodeId, double>> Planner::distancesFrom(NodeId from) const {
  std::vector<std::size_t> pred;
  std::vector<ob::Cost> dist;
  impl_->dijkstra(impl_->index(from), std::numeric_limits<std::size_t>::max(), pred, dist);
  std::vector<std::pair<NodeId, double>> out;
  for (std::size_t i = 0; i < dist.size(); ++i)
    if (dist[i].value() < std::numeric_limits<double>::infinity())
      out.emplace_back(impl_->id_at[i], dist[i].value());
  return out;
}

void Planner::addNode(const MapNode& node) { impl_->addNode(node); }

void Planner::removeNode(NodeId id) {
  const unsigned int i = impl_->index(id);
  impl_->data->removeVertex(i);
  // PlannerData shifted every later vertex down by one; follow it.
  impl_->id_at.erase(impl_->id_at.begin() + i);
  impl_->index_of.erase(id);
  for (unsigned int k = i; k < impl_->id_at.size(); ++k) impl_->index_of[impl_->id_at[k]] = k;
  impl_->si->freeState(impl_->states.at(id));
  impl_->states.erase(id);
}

void Planner::setEdge(const MapEdge& edge) { impl_->setEdge(edge); }

void Planner::removeEdge(NodeId from, NodeId to) {
  if (!impl_->data->removeEdge(impl_->index(from), impl_->index(to)))
    throw InputError("no edge " + std::to_string(from) + " -> " + std::to_string(to) +
                     " in the planning graph");
}

std::size_t Planner::vertexCount() const { return impl_->data->numVertices(); }
std::size_t Planner::edgeCount() const { return impl_->data->numEdges(); }
unsigned int Planner::vertexIndex(NodeId id) const { return impl_->index(id); }
NodeId Planner::nodeAt(unsigned int index) const {
  if (index >= impl_->id_at.size()) throw std::out_of_range("Planner::nodeAt");
  return impl_->id_at[index];
}
const ob::PlannerData& Planner::plannerData() const { return *impl_->data; }

}  // namespace gnm
