#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <iomanip>

#include "app/model_learner.h"
#include "cli/command_context.h"
#include "cli/command_options.h"
#include "core/json_writer.h"
#include "dataset/dataset_collector.h"
#include "robots/robot_catalog.h"

namespace gnm::cli {

void registerDatasetCommands(CLI::App& app, CommandContext& ctx) {
  auto* dataset = addCommandGroup(app, "dataset", "Make GNM training data in the simulator");

  auto o = std::make_shared<CollectOptions>();
  auto robots = std::make_shared<std::vector<std::string>>();
  auto json = std::make_shared<bool>(false);
  auto policy = std::make_shared<std::string>();
  auto* collect = dataset->add_subcommand(
      "collect",
      "Drive simulated robots along collision-free routes through many worlds and write the\n"
      "authors' dataset format (per robot: trajectories of 0.jpg.. + traj_data.pkl, splits,\n"
      "data_config.yaml). Whole worlds are held out for the test split. Resumable: run it again\n"
      "to finish an interrupted collection.");
  collect->add_option("--worlds", o->world_files, "World files (.ot/.bt) to drive in");
  collect->add_option("--generate", o->generate,
                      "Also generate this many worlds (cycling the styles)");
  collect->add_option("--styles", o->styles, "Styles for generated worlds (default: all)")
      ->delimiter(',');
  collect->add_option("--world-size", o->world_size,
                      "Metres per side of generated worlds (default: the style's)");
  collect->add_option("--robots", *robots, "Robot names or files, one dataset each")
      ->required()
      ->delimiter(',');
  collect->add_option("--out", o->out, "Dataset folder")->required();
  collect->add_option("--trajectories", o->trajectories, "Trajectories per world and robot")
      ->capture_default_str();
  collect->add_option("--length", o->route_length, "Metres per trajectory")->capture_default_str();
  collect
      ->add_option(
          "--exploration", o->exploration_fraction,
          "Share of trajectories that wander through several legs (the rest are goal-directed)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  collect
      ->add_option("--steer-noise", o->steer_noise,
                   "Operator steering wander, up to this fraction of max_w (drifts and "
                   "corrections for closed-loop training; 0: a perfect tracker)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  collect
      ->add_option("--test-fraction", o->test_fraction, "Share of the worlds held out for testing")
      ->capture_default_str();
  collect->add_option("--max-seconds", o->max_seconds, "Simulated seconds per trajectory at most")
      ->capture_default_str();
  collect->add_option("--seed", o->seed, "Seed of the whole collection")->capture_default_str();
  collect->add_option("--jpeg-quality", o->jpeg_quality, "JPEG quality of the frames")
      ->check(CLI::Range(10, 100))
      ->capture_default_str();
  auto mount_jitter = std::make_shared<std::vector<double>>();
  collect
      ->add_option("--mount-jitter", *mount_jitter,
                   "H,P,Y: each drive's camera mount differs from the robot's by up to H metres "
                   "of height, P degrees of pitch and Y of yaw (a third keep the robot's)")
      ->delimiter(',')
      ->expected(3);
  collect->add_flag("--second-view", o->second_view,
                    "Also render every frame from a second mount, drawn the same way, into "
                    "<trajectory>/view/ (cross-mount pairs for the distance model)");
  collect
      ->add_option("--recovery", o->recovery,
                   "Recovery branches per drive: trajectories that start turned (up to 90 deg), "
                   "shifted (up to 1 m), stopped or slowed off the route, context rendered along "
                   "the motion that led there, then an expert drives back onto the route")
      ->capture_default_str();
  collect
      ->add_option("--recovery-weight", o->recovery_weight,
                   "Sampling weight of the <robot>_recovery datasets in data_config.yaml")
      ->capture_default_str();
  collect
      ->add_option("--recovery-seconds", o->recovery_seconds,
                   "Seconds the expert drives from each branch's state")
      ->capture_default_str();
  collect->add_option("--policy", *policy,
                      "DAgger: a model bundle (MODEL.yaml) that drives each drive's route itself; "
                      "the --recovery N branches start at states it reached (<robot>_dagger)");
  collect->add_option("--dataset-suffix", o->dataset_suffix,
                      "Appended to each dataset's name in data_config.yaml (e.g. _recovery), so "
                      "that collections of the same robots train side by side");
  collect->add_flag("--json", *json, "Print the summary as JSON");
  collect->callback([&ctx, o, robots, json, mount_jitter, policy] {
    if (!mount_jitter->empty()) {
      o->mount_height_jitter = (*mount_jitter)[0];
      o->mount_pitch_jitter_deg = (*mount_jitter)[1];
      o->mount_yaw_jitter_deg = (*mount_jitter)[2];
    }
    ctx.run = [&ctx, o, robots, json, policy] {
      if (!policy->empty())
        o->learner = std::make_shared<app::ModelLearner>(GnmModel::load(*policy));
      RobotCatalog catalog;
      for (const auto& r : *robots) o->robots.push_back(catalog.load(r));
      DatasetCollector collector(*o);
      collector.validate();
      const auto t0 = std::chrono::steady_clock::now();
      const bool tty = isatty(STDERR_FILENO);
      const CollectSummary s = collector.run([&](const CollectProgress& p) {
        const double secs =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const int width = 30, filled = p.total ? width * p.done / p.total : width;
        std::fprintf(stderr, "%scollect [%s%s] %d/%d trajectories, %lld frames, %.0f s  %s%s",
                     tty ? "\r" : "", std::string(filled, '=').c_str(),
                     std::string(width - filled, ' ').c_str(), p.done, p.total, p.frames, secs,
                     p.current.c_str(), tty ? "\033[K" : "\n");
      });
      if (tty) std::fprintf(stderr, "\n");
      for (const auto& name : s.empty_datasets)
        std::fprintf(stderr,
                     "warning: no usable trajectory for robot '%s' (routes too short for "
                     "%d frames, or every drive collided); it is left out of data_config.yaml\n",
                     name.c_str(), o->min_frames);
      const double secs =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (*json) {
        JsonWriter j;
        j.beginObject().field("out", o->out).field("trajectories", s.trajectories);
        j.field("resumed", s.resumed).field("dropped", s.dropped).field("frames", s.frames);
        j.field("recovery", s.recovery);
        j.key("dropped_because").beginObject();
        for (const auto& [why, n] : s.dropped_because) j.field(why, n);
        j.endObject();
        j.field("seconds", secs).key("datasets").beginArray();
        for (const auto& d : s.datasets)
          j.beginObject()
              .field("name", d.name)
              .field("train", d.train)
              .field("test", d.test)
              .field("frames", d.frames)
              .field("metric_waypoint_spacing", d.metric_waypoint_spacing)
              .endObject();
        j.endArray().endObject();
        ctx.out << j.str() << "\n";
      } else {
        ctx.out << "wrote " << o->out << ": " << s.trajectories << " trajectories (" << s.resumed
                << " from an earlier run, " << s.recovery << " recovery branches, " << s.dropped
                << " dropped as too short), " << s.frames << " frames in " << std::fixed
                << std::setprecision(0) << secs << " s\n";
        if (!s.dropped_because.empty()) {
          ctx.out << "dropped drives ended by:";
          for (const auto& [why, n] : s.dropped_because) ctx.out << " " << why << " " << n << ";";
          ctx.out << "\n";
        }
        ctx.out << "train worlds " << s.train_worlds.size() << ", test worlds "
                << s.test_worlds.size() << "\n";
        for (const auto& d : s.datasets)
          ctx.out << "  " << std::left << std::setw(12) << d.name << " train " << d.train
                  << ", test " << d.test << ", " << d.frames << " frames, " << std::setprecision(3)
                  << d.metric_waypoint_spacing << " m per sample\n";
      }
      return s.trajectories > 0 ? 0 : 1;
    };
  });
}

}  // namespace gnm::cli
