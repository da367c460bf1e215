#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "dataset/branch_starts.h"
#include "robots/robot_config.h"

namespace gnm {

// What `gnm dataset collect` makes: simulated robots driven by the scripted teleoperator along
// collision-free routes through many worlds, written in the authors' GNM dataset format:
//
//   OUT/<robot>/<trajectory>/{0.jpg, 1.jpg, ..., traj_data.pkl}
//        traj_data.pkl: {"position": float64 [T, 2] (world x, y, m), "yaw": float64 [T] (rad)}
//   OUT/splits/<robot>/{train,test}/traj_names.txt   one trajectory folder name a line
//   OUT/data_config.yaml                              per dataset: metric_waypoint_spacing, ...
//   OUT/worlds/*.ot                                   the generated worlds (with --generate)
//   OUT/<robot>/<trajectory>/view/{0.jpg, ...}        with second_view: the same poses seen
//                                                      from another mount of the camera
//
// One dataset per robot (embodiment), as the authors keep one per platform. Whole worlds are
// held out: every trajectory of a test world is in the test split, none in train. Trajectories
// are named and seeded by (world, robot, index), so a second run skips the finished ones and
// makes exactly the ones that are missing (resumable).
struct CollectOptions {
  std::vector<std::string> world_files;  // existing worlds
  int generate = 0;                      // and this many generated ones
  std::vector<std::string> styles;       // styles to cycle through (empty: all)
  double world_size = 0;                 // metres per side of generated worlds (0: style default)
  std::vector<RobotConfig> robots;
  std::string out;
  int trajectories = 4;        // per world and robot
  double route_length = 15.0;  // metres per trajectory (goal-directed; exploration chains legs)
  double exploration_fraction = 0.5;  // share of trajectories that wander through several legs
  // The scripted operator's steering wanders: an Ornstein-Uhlenbeck perturbation of w of up to
  // this fraction of max_w (each trajectory draws its own level in [0, steer_noise]), so the
  // data holds drifts off the route and the corrections back, which a closed-loop policy needs
  // and a perfect tracker never shows. 0 turns it off.
  double steer_noise = 0.0;
  double steer_noise_tau = 1.0;  // seconds: how long one swerve lasts
  double test_fraction = 0.2;    // share of the worlds held out for the test split
  double max_seconds = 300.0;    // simulated seconds per trajectory at most
  int min_frames = 20;           // shorter trajectories are dropped (context + horizon + margin)
  std::uint64_t seed = 1;
  int jpeg_quality = 90;
  // The camera's placement on the robot varies: each trajectory draws its camera's mount
  // (height, pitch and yaw changed by up to these amounts, uniformly; a third of the drives
  // keep the configured mount), so that a model learns places rather than one mount's view.
  double mount_height_jitter = 0.0;  // metres
  double mount_pitch_jitter_deg = 0.0;
  double mount_yaw_jitter_deg = 0.0;
  // Also render every frame from a second mount, drawn the same way, into view/: a map recorded
  // with one placement and a robot driving with another see the same place differently, and
  // a distance model can only learn that from pairs of views of one pose.
  bool second_view = false;
  // Recovery branches per drive: trajectories named <drive>_r<j> that each start in a state the
  // operator never drives into (turned up to kRecoveryMaxHeadingDeg off the route, shifted up to
  // kRecoveryMaxLateral sideways, stopped, or slowed), seen through a context rendered along the
  // motion that led there (the route's own past motion, moved rigidly to end in that state), and
  // then an expert that sees the world (pure pursuit on the route) drives back onto the route and
  // along it for recovery_seconds. Their future waypoints and goals depend on the route, not on
  // the past frames: the labels that teach a policy to turn toward its goal. Ground truth makes
  // the labels; nothing drives by it at run time. Same on-disk format as the drives.
  // The branches of a robot form their own dataset, <robot>_recovery, with the drives' sample
  // spacing and this sampling weight in data_config.yaml (train.py draws a dataset in
  // proportion to weight x observations).
  int recovery = 0;
  double recovery_weight = 1.0;
  // The expert's drive from a branch's state. Training's action loss looks 2-10 samples ahead
  // and its goals up to 20: a branch much longer than that adds samples of a robot already back
  // on its route, diluting the states the branch is for.
  double recovery_seconds = 4.0;
  // DAgger: with a learner, the branches start at states the learner reached driving the drive's
  // route itself (its own context, the frames it saw), not at drawn perturbations; they form
  // the dataset <robot>_dagger. One learner for every robot, used from this thread only.
  std::shared_ptr<Learner> learner;
  LearnerDriveOptions learner_drive;
  // Appended to every dataset's name in data_config.yaml (folders keep the robot's name), so
  // that several collections of the same robots train side by side (names must be unique).
  std::string dataset_suffix;
};

struct CollectProgress {
  int done = 0, total = 0, skipped = 0, dropped = 0;
  long long frames = 0;
  std::string current;
};

struct CollectSummary {
  int trajectories = 0, resumed = 0, dropped = 0;
  int recovery = 0;                            // of the trajectories, recovery branches
  std::map<std::string, int> dropped_because;  // why the dropped drives ended early
  long long frames = 0;
  std::vector<std::string> train_worlds, test_worlds;
  struct Dataset {
    std::string name;
    int train = 0, test = 0;
    long long frames = 0;
    double metric_waypoint_spacing = 0;
  };
  std::vector<Dataset> datasets;
  std::vector<std::string> empty_datasets;  // robots none of whose trajectories could be used
};

class DatasetCollector {
 public:
  explicit DatasetCollector(CollectOptions options);
  // Checks every world and robot before anything is driven (InputError naming the bad one).
  void validate();
  CollectSummary run(const std::function<void(const CollectProgress&)>& progress = {});

 private:
  CollectOptions options_;
  std::vector<std::string> worlds_;  // resolved world files
};

}  // namespace gnm
