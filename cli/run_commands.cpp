// gnm run show|info: read a navigation run log (policy/run_log.h) and draw or summarise it.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "app/image_file.h"
#include "cli/command_context.h"
#include "cli/command_options.h"
#include "cli/run_paths.h"
#include "core/errors.h"
#include "core/json_writer.h"
#include "policy/run_log.h"
#include "robots/sim/top_view.h"
#include "robots/sim/world.h"

namespace gnm::cli {
namespace {
namespace fs = std::filesystem;

constexpr double kPixelsPerMetre = 50.0;
const cv::Scalar kTrueColour(40, 200, 255);  // amber: the simulator's true path
const cv::Scalar kOdomColour(200, 160, 60);  // blue-grey: odometry (aligned at the start)

// Odometry aligned to the true path's start when there is one (so both draw in world frame).
std::vector<Eigen::Vector2d> odometryPoints(const RunLogData& d) {
  std::vector<Eigen::Vector2d> out;
  if (d.steps.empty()) return out;
  Pose2 align;
  if (d.steps.front().true_pose)
    align = *d.steps.front().true_pose * d.steps.front().odometry.inverse();
  for (const auto& s : d.steps) out.push_back((align * s.odometry).translation());
  return out;
}

// Where the robot was (true pose, else odometry) at time t.
std::optional<Eigen::Vector2d> whereAt(const RunLogData& d, double t) {
  const RunLogStep* best = nullptr;
  for (const auto& s : d.steps)
    if (!best || std::abs(s.t - t) < std::abs(best->t - t)) best = &s;
  if (!best) return std::nullopt;
  return best->true_pose ? best->true_pose->translation() : best->odometry.translation();
}

cv::Mat drawRun(const RunLogData& d, const std::string& world_path) {
  const auto odom = odometryPoints(d);
  const auto truth = truePoints(d);
  cv::Mat image;
  std::function<cv::Point2f(const Eigen::Vector2d&)> px;
  std::unique_ptr<sim::TopView> view;
  if (!world_path.empty()) {
    const sim::World world = sim::World::load(world_path);
    sim::TopView::Options opt;
    opt.pixels_per_metre = kPixelsPerMetre;
    view = std::make_unique<sim::TopView>(world, opt);
    if (odom.size() > 1) view->drawPath(odom, kOdomColour, 1);
    if (truth.size() > 1) view->drawPath(truth, kTrueColour, 2);
    image = view->image().clone();
    sim::TopView* v = view.get();
    px = [v](const Eigen::Vector2d& p) { return v->toPixel(p.x(), p.y()); };
  } else {
    // No world: the odometry on a plain grid, fitted to the picture.
    constexpr int kSide = 800, kMargin = 40;
    Eigen::Vector2d lo(0, 0), hi(1, 1);
    if (!odom.empty()) {
      lo = hi = odom.front();
      for (const auto& p : odom) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    }
    const double span = std::max({hi.x() - lo.x(), hi.y() - lo.y(), 1.0});
    const double scale = (kSide - 2 * kMargin) / span;
    image = cv::Mat(kSide, kSide, CV_8UC3, cv::Scalar(250, 250, 250));
    px = [=](const Eigen::Vector2d& p) {
      return cv::Point2f(static_cast<float>(kMargin + (p.x() - lo.x()) * scale),
                         static_cast<float>(kSide - kMargin - (p.y() - lo.y()) * scale));
    };
    for (double g = std::floor(lo.x()); g <= hi.x() + 1; g += 1.0)
      cv::line(image, px({g, lo.y() - 1}), px({g, hi.y() + 1}), cv::Scalar(225, 225, 225));
    for (double g = std::floor(lo.y()); g <= hi.y() + 1; g += 1.0)
      cv::line(image, px({lo.x() - 1, g}), px({hi.x() + 1, g}), cv::Scalar(225, 225, 225));
    for (std::size_t i = 1; i < odom.size(); ++i)
      cv::line(image, px(odom[i - 1]), px(odom[i]), kOdomColour, 2, cv::LINE_AA);
    if (!odom.empty()) {
      cv::circle(image, px(odom.front()), 6, cv::Scalar(60, 200, 60), -1, cv::LINE_AA);
      cv::circle(image, px(odom.back()), 6, cv::Scalar(60, 60, 230), -1, cv::LINE_AA);
    }
  }
  for (const auto& e : d.events) {
    if (e.kind != "collision" && e.kind != "recovery" && e.kind != "model_failure") continue;
    const auto at = whereAt(d, e.t);
    if (!at) continue;
    const cv::Point2f p = px(*at);
    const cv::Scalar c = e.kind == "collision" ? cv::Scalar(0, 0, 255) : cv::Scalar(200, 0, 200);
    cv::drawMarker(image, p, c, cv::MARKER_TILTED_CROSS, 14, 2, cv::LINE_AA);
  }
  // Caption: outcome, goal, steps.
  const std::string caption = d.meta.robot + " -> " + d.meta.goal_kind + " " + d.meta.goal_value +
                              ": " + d.meta.outcome + ", " + std::to_string(d.steps.size()) +
                              " steps";
  const int band = 22;
  cv::Mat framed(image.rows + band, std::max(image.cols, 360), CV_8UC3, cv::Scalar(30, 30, 30));
  image.copyTo(framed(cv::Rect(0, band, image.cols, image.rows)));
  cv::putText(framed, caption, {6, 16}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(240, 240, 240),
              1, cv::LINE_AA);
  return framed;
}

double pathLength(const std::vector<Eigen::Vector2d>& p) {
  double s = 0;
  for (std::size_t i = 1; i < p.size(); ++i) s += (p[i] - p[i - 1]).norm();
  return s;
}

// The step nearest `t` seconds into the run, and why: each stage's decision.
int printStep(std::ostream& out, const RunLogData& d, double t, bool json) {
  if (d.steps.empty()) throw InputError("the run log has no steps");
  const auto nearest = std::min_element(
      d.steps.begin(), d.steps.end(),
      [&](const auto& a, const auto& b) { return std::abs(a.t - t) < std::abs(b.t - t); });
  const RunLogStep& s = *nearest;
  if (json) {
    JsonWriter j;
    j.beginObject()
        .field("t", s.t)
        .field("seq", static_cast<long long>(s.seq))
        .field("mode", s.mode);
    j.key("node");
    s.node ? j.value(*s.node) : j.null();
    j.field("distance", s.distance);
    j.key("subgoal");
    s.subgoal ? j.value(*s.subgoal) : j.null();
    j.field("v", s.command.v).field("vy", s.command.vy).field("w", s.command.w);
    j.key("why").beginObject();
    for (const auto& [stage, decision] : s.why) j.field(stage, decision);
    j.endObject().endObject();
    out << j.str() << "\n";
    return 0;
  }
  out << std::fixed << std::setprecision(2) << "t " << s.t << " s (step seq " << s.seq << "), "
      << s.mode << ": v " << s.command.v << " m/s, w " << s.command.w << " rad/s\n";
  if (s.why.empty()) out << "  (no stage decisions logged at this step)\n";
  for (const auto& [stage, decision] : s.why)
    out << "  " << std::left << std::setw(10) << stage << std::right << decision << "\n";
  return 0;
}

}  // namespace

void registerRunCommands(CLI::App& app, CommandContext& ctx) {
  auto* run = addCommandGroup(app, "run", "Inspect navigation run logs (gnm navigate --log DIR)");
  {
    auto* cmd = run->add_subcommand(
        "show", "Draw a run: over the world's top view when simulated, else its odometry");
    auto dir = std::make_shared<std::string>();
    auto out = std::make_shared<std::string>();
    auto world = std::make_shared<std::string>();
    cmd->add_option("log", *dir, "The run log directory")->required();
    cmd->add_option("--out", *out, "The PNG file to write")->required();
    cmd->add_option("--world", *world,
                    "World to draw under the run (default: the log's sim world)");
    cmd->callback([&ctx, dir, out, world] {
      ctx.run = [&ctx, dir, out, world] {
        const RunLogData d = RunLog::read(*dir);
        std::string w = !world->empty() ? *world : d.meta.world;
        if (world->empty() && !w.empty() && !fs::exists(w))
          throw InputError(*dir + ": the run's world " + w + " is gone (give --world W.ot)");
        const cv::Mat picture = drawRun(d, w);
        app::writeImageFile(*out, picture);
        ctx.out << "wrote " << *out << " (" << picture.cols << "x" << picture.rows << ", "
                << d.steps.size() << " steps, " << d.meta.outcome
                << (w.empty() ? ", odometry only" : ", over " + w) << ")\n";
        return 0;
      };
    });
  }
  {
    auto* cmd =
        run->add_subcommand("info", "Summarise a run log, or say why it did what it did at a step");
    auto dir = std::make_shared<std::string>();
    auto json = std::make_shared<bool>(false);
    auto at = std::make_shared<double>(-1);
    cmd->add_option("log", *dir, "The run log directory")->required();
    addJsonFlag(cmd, *json);
    cmd->add_option("--at", *at,
                    "Seconds into the run: print the step nearest then, with what each "
                    "navigator stage decided")
        ->check(CLI::NonNegativeNumber);
    cmd->callback([&ctx, dir, json, at] {
      ctx.run = [&ctx, dir, json, at] {
        const RunLogData d = RunLog::read(*dir);
        if (*at >= 0) return printStep(ctx.out, d, *at, *json);
        const double odom_len = pathLength(odometryPoints(d));
        const auto truth = truePoints(d);
        std::size_t collisions = 0;
        for (const auto& e : d.events) collisions += e.kind == "collision" ? 1 : 0;
        if (*json) {
          JsonWriter j;
          j.beginObject().field("log", *dir).field("robot", d.meta.robot).field("map", d.meta.map);
          j.field("goal_kind", d.meta.goal_kind).field("goal", d.meta.goal_value);
          j.field("goal_node", d.meta.goal_node).field("outcome", d.meta.outcome);
          j.field("reason", d.meta.reason).field("duration", d.meta.duration);
          j.field("steps", static_cast<long long>(d.steps.size()));
          j.field("events", static_cast<long long>(d.events.size()));
          j.field("collisions", static_cast<long long>(collisions));
          j.field("odometry_length", odom_len);
          if (!truth.empty()) j.field("true_length", pathLength(truth));
          j.endObject();
          ctx.out << j.str() << "\n";
          return 0;
        }
        ctx.out << *dir << "\n"
                << "  robot     " << d.meta.robot << "\n"
                << "  map       " << d.meta.map << "\n"
                << "  goal      " << d.meta.goal_kind << " " << d.meta.goal_value << " (node "
                << d.meta.goal_node << ")\n"
                << "  outcome   " << d.meta.outcome << ": " << d.meta.reason << "\n"
                << "  duration  " << std::fixed << std::setprecision(1) << d.meta.duration << " s, "
                << d.steps.size() << " steps, " << d.events.size() << " events, " << collisions
                << " collisions\n"
                << "  path      " << std::setprecision(2) << odom_len << " m by odometry";
        if (!truth.empty()) ctx.out << ", " << pathLength(truth) << " m true";
        ctx.out << "\n";
        return 0;
      };
    });
  }
}

}  // namespace gnm::cli
