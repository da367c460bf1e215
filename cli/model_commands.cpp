#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <sstream>

#include "app/image_file.h"
#include "cli/command_context.h"
#include "cli/command_options.h"
#include "core/errors.h"
#include "core/json_writer.h"
#include "eval/policy_probe.h"
#include "policy/gnm_model.h"
#include "robots/robot_catalog.h"
#include "robots/sim/world.h"

namespace gnm::cli {
namespace {

cv::Mat readImage(const std::string& path) {
  cv::Mat img = cv::imread(path, cv::IMREAD_UNCHANGED);
  if (img.empty())
    throw InputError(path + ": cannot read as an image (missing file or not PNG/JPEG)");
  if (img.depth() != CV_8U) throw InputError(path + ": expected an 8-bit image");
  if (img.channels() != 3 && img.channels() != 1 && img.channels() != 4)
    throw InputError(path + ": has " + std::to_string(img.channels()) +
                     " channels; expected a colour (3) or grey (1) image");
  return img;
}

long peakRssKb() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::stol(line.substr(6));
  return -1;
}

std::vector<int> parseBatches(const std::string& text) {
  std::vector<int> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      const int b = std::stoi(item);
      if (b < 1) throw std::invalid_argument("");
      out.push_back(b);
    } catch (const std::exception&) {
      throw InputError("--batch: '" + item + "' is not a positive integer (e.g. --batch 1,20)");
    }
  }
  if (out.empty()) throw InputError("--batch: give at least one batch size");
  return out;
}

cv::Mat randomImage(std::mt19937& rng, int w, int h) {
  cv::Mat img(h, w, CV_8UC3);
  cv::randu(img, cv::Scalar::all(0), cv::Scalar::all(255));
  (void)rng;
  return img;
}

// Projects a ground point (metres, robot frame) into the camera image; false if behind it.
bool projectGround(const CameraConfig& cam, int width, int height, double x, double y,
                   cv::Point2f& px) {
  const double cx = x - cam.offset.x(), cy = y - cam.offset.y();
  const double yaw = cam.yaw_deg * std::numbers::pi / 180,
               pitch = cam.pitch_deg * std::numbers::pi / 180;
  // camera frame: forward f, left l, up u
  const double f0 = std::cos(yaw) * cx + std::sin(yaw) * cy;
  const double l = -std::sin(yaw) * cx + std::cos(yaw) * cy;
  const double u0 = -cam.mount_height;
  const double f = std::cos(pitch) * f0 - std::sin(pitch) * u0;
  const double u = std::sin(pitch) * f0 + std::cos(pitch) * u0;
  const double fov = cam.fov_deg * std::numbers::pi / 180;
  if (cam.model == CameraModel::kPinhole) {
    if (f <= 1e-3) return false;
    const double focal = (width / 2.0) / std::tan(fov / 2);
    px = cv::Point2f(width / 2.0 - focal * l / f, height / 2.0 - focal * u / f);
  } else {
    const double r = std::sqrt(l * l + u * u);
    const double theta = std::atan2(r, f);
    if (theta > fov / 2) return false;
    const double focal = (width / 2.0) / (fov / 2);
    const double rho = focal * theta;
    px = cv::Point2f(width / 2.0 - (r > 0 ? rho * l / r : 0),
                     height / 2.0 - (r > 0 ? rho * u / r : 0));
  }
  return px.x >= 0 && px.y >= 0 && px.x < width && px.y < height;
}

void drawPrediction(const cv::Mat& frame, const GnmPrediction& p, const RobotConfig* robot,
                    const std::string& path) {
  constexpr int kScale = 4;  // draw on an enlarged copy so lines and text are legible
  cv::Mat bgr;
  if (frame.channels() == 1)
    cv::cvtColor(frame, bgr, cv::COLOR_GRAY2BGR);
  else if (frame.channels() == 4)
    cv::cvtColor(frame, bgr, cv::COLOR_BGRA2BGR);
  else
    bgr = frame.clone();
  cv::Mat canvas;
  cv::resize(bgr, canvas, bgr.size() * kScale, 0, 0, cv::INTER_NEAREST);
  if (robot) {
    const double unit = robot->metresPerWaypointUnit();
    cv::Point2f prev;
    bool have_prev = projectGround(robot->camera, bgr.cols, bgr.rows, 0.3, 0, prev);
    for (size_t i = 0; i < p.waypoints.size(); ++i) {
      cv::Point2f px;
      if (!projectGround(robot->camera, bgr.cols, bgr.rows, p.waypoints[i].x * unit,
                         p.waypoints[i].y * unit, px)) {
        have_prev = false;
        continue;
      }
      if (have_prev) cv::line(canvas, prev * kScale, px * kScale, {0, 255, 255}, 2, cv::LINE_AA);
      cv::circle(canvas, px * kScale, 5, {0, 0, 255}, -1, cv::LINE_AA);
      prev = px;
      have_prev = true;
    }
  }
  // Top-down inset in normalised units: robot at the bottom centre, x forward = up.
  const int inset = canvas.rows / 3;
  const cv::Rect box(canvas.cols - inset - 8, 8, inset, inset);
  canvas(box) *= 0.3;
  cv::rectangle(canvas, box, {255, 255, 255}, 1);
  double extent = 1.0;
  for (const auto& w : p.waypoints)
    extent = std::max({extent, std::abs(double(w.x)), 2 * std::abs(double(w.y))});
  const double s = (inset - 16) / extent;
  const cv::Point2f origin(box.x + inset / 2.0f, box.y + inset - 8.0f);
  cv::Point2f last = origin;
  for (const auto& w : p.waypoints) {
    const cv::Point2f q(origin.x - w.y * s, origin.y - w.x * s);
    cv::line(canvas, last, q, {0, 255, 255}, 2, cv::LINE_AA);
    cv::circle(canvas, q, 4, {0, 0, 255}, -1, cv::LINE_AA);
    cv::line(canvas, q, q + cv::Point2f(-w.sin_yaw, -w.cos_yaw) * 10, {0, 255, 0}, 1, cv::LINE_AA);
    last = q;
  }
  cv::circle(canvas, origin, 4, {255, 255, 255}, -1);
  std::ostringstream label;
  label << std::fixed << std::setprecision(2) << "distance " << p.distance;
  cv::putText(canvas, label.str(), {8, canvas.rows - 10}, cv::FONT_HERSHEY_SIMPLEX, 0.6,
              {255, 255, 255}, 2, cv::LINE_AA);
  app::writeImageFile(path, canvas);
}

struct ModelOptions {
  std::string model;
  int threads = 2;
};

void addModelArg(CLI::App* cmd, ModelOptions& o) {
  cmd->add_option("model", o.model, "Model bundle: NAME.yaml (with NAME.onnx beside it)")
      ->required();
  cmd->add_option("--threads", o.threads, "OpenCV worker threads")->capture_default_str();
}

// Offset sizes from a comma list ("0,10,20"); each at most `max`, and > 0 unless zero is allowed.
// Every size but 0 is probed both ways (left and right).
void addOffsets(const std::string& text, const std::string& flag, PerturbationKind kind,
                bool allow_zero, double max, std::vector<Perturbation>& out) {
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    double v = 0;
    std::size_t used = 0;
    try {
      v = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size() || !std::isfinite(v) || v < 0 || v > max ||
        (v == 0 && !allow_zero)) {
      std::ostringstream msg;
      msg << flag << ": '" << item << "' is not an offset size in "
          << (allow_zero ? "[0, " : "(0, ") << max
          << "] (sizes, comma-separated; each is probed left and right)";
      throw InputError(msg.str());
    }
    out.push_back({kind, v});
    if (v > 0) out.push_back({kind, -v});
  }
}

// gnm model probe: does the policy turn toward the goal from states off the route?
void addProbe(CLI::App* model, CommandContext& ctx) {
  struct Opts {
    ModelOptions m;
    std::string world, robot, headings = "0,10,20,45,90", laterals = "0.3,0.6", stopped = "0,45";
    int places = 20, goal_steps = 6, waypoint = -1;
    double route_length = 8;
    std::uint64_t seed = 1;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  auto* c = model->add_subcommand(
      "probe",
      "Perturb a simulated robot off a route (heading, lateral, stopped) and score whether the "
      "model's waypoints turn toward a goal ahead, against continuing the context's motion");
  addModelArg(c, o->m);
  addWorldOption(c, o->world);
  c->add_option("--robot", o->robot, "Robot name or YAML file (its camera, size and speed)")
      ->required();
  c->add_option("--headings", o->headings, "Heading offsets in degrees, each left and right")
      ->capture_default_str();
  c->add_option("--laterals", o->laterals, "Sideways offsets in metres, each left and right")
      ->capture_default_str();
  c->add_option("--stopped", o->stopped, "Heading offsets (deg) of a robot standing still")
      ->capture_default_str();
  c->add_option("--states", o->places, "Places on routes to perturb")->capture_default_str();
  c->add_option("--goal-steps", o->goal_steps, "The goal is this many steps ahead on the route")
      ->capture_default_str();
  c->add_option("--route-length", o->route_length, "Metres per planned route")
      ->capture_default_str();
  c->add_option("--waypoint", o->waypoint,
                "Predicted waypoint whose direction is scored (0-based; default the robot's "
                "controller.waypoint_index)");
  c->add_option("--seed", o->seed, "Seed for the routes and places")->capture_default_str();
  addJsonFlag(c, o->json);
  c->callback([&ctx, o] {
    ctx.run = [&ctx, o] {
      eval::PolicyProbeOptions po;
      addOffsets(o->headings, "--headings", PerturbationKind::kHeading, true, kMaxHeadingOffsetDeg,
                 po.states.perturbations);
      addOffsets(o->laterals, "--laterals", PerturbationKind::kLateral, false, kMaxLateralOffset,
                 po.states.perturbations);
      addOffsets(o->stopped, "--stopped", PerturbationKind::kStopped, true, kMaxHeadingOffsetDeg,
                 po.states.perturbations);
      if (po.states.perturbations.empty())
        throw InputError("give at least one of --headings, --laterals, --stopped");
      if (o->places < 1) throw InputError("--states: give at least 1 place");
      if (o->waypoint < -1) throw InputError("--waypoint: expected an index >= 0");
      const RobotConfig robot = RobotCatalog().load(o->robot);
      const sim::World world = sim::World::load(o->world);
      auto m = GnmModel::load(o->m.model, {o->m.threads, 1});
      po.states.bases = o->places;
      po.states.goal_steps = o->goal_steps;
      po.states.route_length = o->route_length;
      po.states.seed = o->seed;
      po.states.render_threads = o->m.threads;
      po.waypoint_index = o->waypoint >= 0 ? o->waypoint : robot.controller.waypoint_index;
      const eval::PolicyProbeReport report = eval::runPolicyProbe(*m, world, robot, po);
      if (o->json) {
        JsonWriter j;
        eval::writeProbeJson(j, report);
        ctx.out << j.str() << "\n";
      } else {
        eval::printProbeTable(ctx.out, report);
      }
      return 0;
    };
  });
}

}  // namespace

void registerModelCommands(CLI::App& app, CommandContext& ctx) {
  auto* model =
      addCommandGroup(app, "model", "Inspect, check, benchmark and query GNM model bundles");

  // gnm model info
  auto info_opts = std::make_shared<ModelOptions>();
  auto info_json = std::make_shared<bool>(false);
  auto* info =
      model->add_subcommand("info", "Architecture, inputs, outputs, parameters, training card");
  addModelArg(info, *info_opts);
  addJsonFlag(info, *info_json);
  info->callback([&ctx, info_opts, info_json] {
    ctx.run = [&ctx, info_opts, info_json] {
      const ModelBundle b = ModelBundle::load(info_opts->model);
      const PreprocessSpec& pp = b.preprocess;
      if (*info_json) {
        JsonWriter j;
        j.beginObject().field("bundle", b.yaml_path).field("obs_onnx", b.obs_onnx_path);
        j.field("goal_onnx", b.goal_onnx_path);
        j.field("architecture", b.architecture).field("context_size", b.context_size);
        j.field("len_traj_pred", b.len_traj_pred).field("obs_encoding_size", b.obs_encoding_size);
        j.key("image_size").beginArray().value(pp.width).value(pp.height).endArray();
        j.field("preprocess", toString(pp.method)).field("parameters", b.parameters);
        j.field("metric_waypoint_spacing", b.metric_waypoint_spacing);
        j.key("inputs").beginObject().field(b.input_obs, b.obsChannels());
        j.field(b.input_goal, b.goalChannels()).field(b.input_obs_encoding, b.obs_encoding_size);
        j.endObject();
        j.key("card").beginObject();
        for (const auto& [k, v] : b.card) j.field(k, v);
        j.endObject().endObject();
        ctx.out << j.str() << "\n";
        return 0;
      }
      ctx.out << "bundle        " << b.yaml_path << "\n"
              << "graphs        " << b.obs_onnx_path << ", " << b.goal_onnx_path << "\n"
              << "architecture  " << b.architecture << ", " << b.parameters << " parameters\n"
              << "context       " << b.context_size << " past frames + the current one\n"
              << "predicts      " << b.len_traj_pred << " waypoints (x, y, cos, sin), normalised"
              << (b.graph_does_cumsum ? "" : "; cumsum in the runtime")
              << (b.graph_normalises_angle ? "" : "; angle normalised in the runtime") << "\n"
              << "image         " << pp.width << "x" << pp.height << " RGB, " << toString(pp.method)
              << ", mean (" << pp.mean[0] << ", " << pp.mean[1] << ", " << pp.mean[2] << "), std ("
              << pp.std[0] << ", " << pp.std[1] << ", " << pp.std[2] << ")\n"
              << "inputs        " << b.input_obs << " [B, " << b.obsChannels() << ", " << pp.height
              << ", " << pp.width << "], " << b.input_goal << " [B, " << b.goalChannels() << ", "
              << pp.height << ", " << pp.width << "], " << b.input_obs_encoding << " [B, "
              << b.obs_encoding_size << "]\n"
              << "outputs       " << b.output_obs_encoding << " [B, " << b.obs_encoding_size
              << "], " << b.output_dist << " [B, 1], " << b.output_action << " [B, "
              << b.len_traj_pred * b.action_dims << "]\n";
      if (b.metric_waypoint_spacing > 0)
        ctx.out << "trained at    " << b.metric_waypoint_spacing << " m per waypoint unit\n";
      for (const auto& [k, v] : b.card)
        ctx.out << "  " << std::left << std::setw(22) << k << v << "\n";
      return 0;
    };
  });

  // gnm model check
  auto check_opts = std::make_shared<ModelOptions>();
  auto* check =
      model->add_subcommand("check", "Load, run a dummy batch, check shapes and finite outputs");
  addModelArg(check, *check_opts);
  check->callback([&ctx, check_opts] {
    ctx.run = [&ctx, check_opts] {
      auto m = GnmModel::load(check_opts->model, {check_opts->threads, 20});
      const auto& pp = m->bundle().preprocess;
      std::mt19937 rng(1);
      std::vector<cv::Mat> context, goals;
      for (int i = 0; i < m->contextLength(); ++i) context.push_back(randomImage(rng, 160, 120));
      for (int i = 0; i < 3; ++i) goals.push_back(randomImage(rng, 160, 120));
      const auto preds = m->predict(context, goals);
      const auto emb = m->embedding(context);
      bool ok = preds.size() == goals.size() && emb.size() == size_t(m->bundle().obs_encoding_size);
      for (const auto& p : preds)
        ok = ok && p.waypoints.size() == size_t(m->bundle().len_traj_pred);
      ctx.out << (ok ? "ok" : "FAILED") << ": " << m->bundle().yaml_path << " loads; a batch of "
              << goals.size() << " goals at " << pp.width << "x" << pp.height << " gives "
              << preds.size() << " finite distances and " << m->bundle().len_traj_pred
              << " waypoints each; embedding " << emb.size() << " values\n";
      return ok ? 0 : 1;
    };
  });

  // gnm model bench
  auto bench_opts = std::make_shared<ModelOptions>();
  auto bench_batches = std::make_shared<std::string>("1,20");
  auto bench_iters = std::make_shared<int>(20);
  auto bench_json = std::make_shared<bool>(false);
  auto* bench =
      model->add_subcommand("bench", "Latency table of the runtime at the given batch sizes");
  addModelArg(bench, *bench_opts);
  bench->add_option("--batch", *bench_batches, "Comma-separated goal batch sizes")
      ->capture_default_str();
  bench->add_option("--iters", *bench_iters, "Timed repetitions per batch size")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  addJsonFlag(bench, *bench_json);
  bench->callback([&ctx, bench_opts, bench_batches, bench_iters, bench_json] {
    ctx.run = [&ctx, bench_opts, bench_batches, bench_iters, bench_json] {
      const std::vector<int> batches = parseBatches(*bench_batches);
      const int max_batch = *std::max_element(batches.begin(), batches.end());
      auto m = GnmModel::load(bench_opts->model, {bench_opts->threads, max_batch});
      std::mt19937 rng(2);
      std::vector<cv::Mat> context, goals;
      for (int i = 0; i < m->contextLength(); ++i) context.push_back(randomImage(rng, 160, 120));
      for (int i = 0; i < max_batch; ++i) goals.push_back(randomImage(rng, 160, 120));
      JsonWriter j;
      j.beginObject().field("model", m->bundle().yaml_path).field("threads", bench_opts->threads);
      j.key("rows").beginArray();
      if (!*bench_json)
        ctx.out
            << "batch  mean_ms  p50_ms  p90_ms  per_goal_ms   (obs encoder once + goal pass per "
               "goal, preprocessing included, "
            << bench_opts->threads << " threads)\n";
      for (int b : batches) {
        std::vector<cv::Mat> g(goals.begin(), goals.begin() + b);
        m->predict(context, g);  // warm-up: allocates the layers for this batch size
        std::vector<double> ms;
        for (int i = 0; i < *bench_iters; ++i) {
          const auto t0 = std::chrono::steady_clock::now();
          m->predict(context, g);
          ms.push_back(
              std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                  .count());
        }
        std::sort(ms.begin(), ms.end());
        double mean = 0;
        for (double v : ms) mean += v / ms.size();
        const double p50 = ms[ms.size() / 2], p90 = ms[std::min(ms.size() - 1, ms.size() * 9 / 10)];
        j.beginObject().field("batch", b).field("mean_ms", mean).field("p50_ms", p50);
        j.field("p90_ms", p90).endObject();
        if (!*bench_json)
          ctx.out << std::setw(5) << b << std::fixed << std::setprecision(2) << std::setw(9) << mean
                  << std::setw(8) << p50 << std::setw(8) << p90 << std::setw(13) << mean / b
                  << "\n";
      }
      j.endArray().field("peak_rss_mb", peakRssKb() / 1024.0).endObject();
      if (*bench_json)
        ctx.out << j.str() << "\n";
      else
        ctx.out << "peak memory (VmHWM): " << peakRssKb() / 1024.0 << " MB\n";
      return 0;
    };
  });

  // gnm model predict
  auto pred_opts = std::make_shared<ModelOptions>();
  auto pred_context = std::make_shared<std::vector<std::string>>();
  auto pred_goal = std::make_shared<std::string>();
  auto pred_robot = std::make_shared<std::string>();
  auto pred_out = std::make_shared<std::string>();
  auto pred_json = std::make_shared<bool>(false);
  auto* predict = model->add_subcommand(
      "predict", "Distance and waypoints for images on disk, with a picture of the waypoints");
  addModelArg(predict, *pred_opts);
  predict
      ->add_option("--context", *pred_context,
                   "Context images, oldest first, the current frame last (context_size + 1)")
      ->required();
  predict->add_option("--goal", *pred_goal, "Goal image")->required();
  predict->add_option("--robot", *pred_robot, "Robot name or file: also print metres and rad");
  predict->add_option("--out", *pred_out, "PNG with the waypoints drawn over the current frame");
  addJsonFlag(predict, *pred_json);
  predict->callback([&ctx, pred_opts, pred_context, pred_goal, pred_robot, pred_out, pred_json] {
    ctx.run = [&ctx, pred_opts, pred_context, pred_goal, pred_robot, pred_out, pred_json] {
      std::vector<cv::Mat> context;
      for (const auto& p : *pred_context) context.push_back(readImage(p));
      const cv::Mat goal = readImage(*pred_goal);
      std::optional<RobotConfig> robot;
      if (!pred_robot->empty()) robot = RobotCatalog().load(*pred_robot);
      auto m = GnmModel::load(pred_opts->model, {pred_opts->threads, 20});
      if (static_cast<int>(context.size()) != m->contextLength())
        throw InputError("--context: the model takes " + std::to_string(m->contextLength()) +
                         " images (context_size " + std::to_string(m->bundle().context_size) +
                         " + the current frame), got " + std::to_string(context.size()));
      const GnmPrediction p = m->predict(context, goal);
      const double unit = robot ? robot->metresPerWaypointUnit() : 0.0;
      if (*pred_json) {
        JsonWriter j;
        j.beginObject()
            .field("distance", static_cast<double>(p.distance))
            .key("waypoints")
            .beginArray();
        for (const auto& w : p.waypoints) {
          j.beginObject().field("x", double(w.x)).field("y", double(w.y));
          j.field("cos", double(w.cos_yaw)).field("sin", double(w.sin_yaw));
          if (robot) j.field("x_m", w.x * unit).field("y_m", w.y * unit);
          j.field("yaw", std::atan2(double(w.sin_yaw), double(w.cos_yaw))).endObject();
        }
        j.endArray().endObject();
        ctx.out << j.str() << "\n";
      } else {
        ctx.out << std::fixed << std::setprecision(3) << "distance " << p.distance << " steps\n";
        ctx.out << "waypoint        x        y   yaw_deg" << (robot ? "     x_m      y_m" : "")
                << "\n";
        for (size_t i = 0; i < p.waypoints.size(); ++i) {
          const auto& w = p.waypoints[i];
          ctx.out << std::setw(8) << i << std::setw(9) << w.x << std::setw(9) << w.y
                  << std::setw(10) << std::atan2(w.sin_yaw, w.cos_yaw) * 180 / std::numbers::pi;
          if (robot) ctx.out << std::setw(9) << w.x * unit << std::setw(9) << w.y * unit;
          ctx.out << "\n";
        }
        if (robot)
          ctx.out << "(metres = units x max_v / frame_rate = units x " << unit << " for "
                  << robot->name << ")\n";
      }
      if (!pred_out->empty())
        drawPrediction(context.back(), p, robot ? &*robot : nullptr, *pred_out);
      return 0;
    };
  });

  addProbe(model, ctx);
}

}  // namespace gnm::cli
