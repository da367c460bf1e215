// The training pipeline at toy size, through the real tools: `gnm dataset collect` in the
// simulator, scripts/train.py for a few steps, export, and the C++ runtime loading the result.
// It checks that the pipeline works, not how good the model is.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "tests/support/run_gnm.h"

namespace gnm::test {
namespace {

namespace fs = std::filesystem;

int countLines(const fs::path& p) {
  std::ifstream in(p);
  int n = 0;
  for (std::string line; std::getline(in, line);) n += !line.empty();
  return n;
}

// A collection with one bad flag: exit 2 naming `needle`, before any robot drives.
void expectRefusedBeforeDriving(const fs::path& out, std::vector<std::string> flags,
                                const std::string& needle) {
  std::vector<std::string> args = {"dataset",  "collect", "--generate", "1",
                                   "--robots", "vizbot",  "--out",      out.string()};
  args.insert(args.end(), flags.begin(), flags.end());
  const auto r = runGnm(args);
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find(needle), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(out / "vizbot"));
}

// Runs a Python check script (written to dir/check.py) on the dataset folder.
RunResult checkDataset(const fs::path& dir, const std::string& script, const fs::path& data) {
  writeFile(dir / "check.py", script);
  return runCommand(shellQuote(GNM_PYTHON) + " " + (dir / "check.py").string() + " " +
                    data.string());
}

TEST(DatasetPipeline, CollectTrainExportAndLoadInTheRuntime) {
  const fs::path dir = tempDir("dataset_pipeline");
  const fs::path data = dir / "data";
  const std::vector<std::string> collect = {
      "dataset", "collect", "--generate", "3", "--world-size", "10", "--robots", "vizbot,rc_car",
      "--out", data.string(), "--trajectories", "1", "--length", "8", "--test-fraction", "0.34",
      "--seed", "3"};
  auto r = runGnm(collect);
  ASSERT_EQ(r.exit_code, 0) << r.out;

  // The authors' format: per trajectory frames + traj_data.pkl, split files, data config.
  ASSERT_TRUE(fs::exists(data / "data_config.yaml"));
  int trajectories = 0;
  for (const char* robot : {"vizbot", "rc_car"}) {
    const int train = countLines(data / "splits" / robot / "train" / "traj_names.txt");
    const int test = countLines(data / "splits" / robot / "test" / "traj_names.txt");
    trajectories += train + test;
    std::ifstream names(data / "splits" / robot / "train" / "traj_names.txt");
    for (std::string name; std::getline(names, name);) {
      EXPECT_TRUE(fs::exists(data / robot / name / "traj_data.pkl")) << name;
      EXPECT_TRUE(fs::exists(data / robot / name / "0.jpg")) << name;
      EXPECT_EQ(name.find("world_002"), std::string::npos) << "the held-out world is in train";
    }
  }
  ASSERT_GE(trajectories, 3);
  const std::string check =
      "import pickle, numpy as np, yaml, sys\n"
      "cfg = yaml.safe_load(open(sys.argv[1] + '/data_config.yaml'))\n"
      "for name, d in cfg['datasets'].items():\n"
      "    assert d['metric_waypoint_spacing'] > 0, name\n"
      "    for t in open(sys.argv[1] + '/splits/' + name + '/train/traj_names.txt').read().split():\n"
      "        p = pickle.load(open(sys.argv[1] + '/' + name + '/' + t + '/traj_data.pkl', 'rb'))\n"
      "        assert p['position'].shape[1] == 2 and p['yaw'].shape == (p['position'].shape[0],)\n"
      "print('dataset ok')\n";
  r = checkDataset(dir, check, data);
  EXPECT_EQ(r.exit_code, 0) << r.out;

  // Running collect again resumes: nothing is driven twice.
  r = runGnm(collect);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find(std::to_string(trajectories) + " from an earlier run"), std::string::npos)
      << r.out;

  r = runCommand(shellQuote(GNM_PYTHON) + " " + shellQuote(sourcePath("scripts/train.py")) +
                 " --data " + data.string() + " --out-dir " + (dir / "run").string() +
                 " --width 0.25 --last-channel 64 --encoding-size 32 --steps 3 --batch 8" +
                 " --threads 1 --on-bad-data skip");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  r = runGnm({"model", "check", (dir / "run" / "gnm.yaml").string()});
  EXPECT_EQ(r.exit_code, 0) << r.out;
}

TEST(DatasetPipeline, CollectsASecondViewFromAnotherCameraMountOfEachPose) {
  const fs::path dir = tempDir("dataset_views");
  const fs::path data = dir / "data";
  auto r = runGnm({"dataset", "collect", "--generate", "1", "--world-size", "10", "--robots",
                   "vizbot", "--out", data.string(), "--trajectories", "3", "--length", "5",
                   "--test-fraction", "0", "--seed", "4", "--mount-jitter", "0.1,10,8",
                   "--second-view"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const std::string check =
      "import os, sys, yaml, cv2, numpy as np\n"
      "root = sys.argv[1]\n"
      "cfg = yaml.safe_load(open(root + '/data_config.yaml'))\n"
      "assert cfg['mount_jitter'] == {'height': 0.1, 'pitch_deg': 10, 'yaw_deg': 8}, cfg\n"
      "differ = 0\n"
      "for t in open(root + '/splits/vizbot/train/traj_names.txt').read().split():\n"
      "    d = root + '/vizbot/' + t\n"
      "    side = yaml.safe_load(open(d + '/gnm_traj.yaml'))\n"
      "    n = side['frames']\n"
      "    views = sorted(os.listdir(d + '/view'))\n"
      "    assert views == sorted(f'{i}.jpg' for i in range(n)), (t, len(views), n)\n"
      "    a, b = side['camera'], side['view_camera']\n"
      "    for m in (a, b):\n"
      "        assert abs(m['yaw_deg']) <= 8 and abs(m['pitch_deg']) <= 10, m\n"
      "    img = cv2.imread(d + '/0.jpg').astype(int)\n"
      "    view = cv2.imread(d + '/view/0.jpg').astype(int)\n"
      "    if a != b:\n"
      "        assert np.abs(img - view).mean() > 2, t\n"
      "        differ += 1\n"
      "assert differ >= 1, 'every drawn pair of mounts was the same'\n"
      "print('views ok', differ)\n";
  r = checkDataset(dir, check, data);
  EXPECT_EQ(r.exit_code, 0) << r.out;

  expectRefusedBeforeDriving(dir / "bad", {"--mount-jitter", "-0.1,10,8"}, "--mount-jitter");
  r = runGnm({"dataset", "collect", "--generate", "1", "--robots", "vizbot", "--out",
              (dir / "bad2").string(), "--mount-jitter", "0.1,10"});
  EXPECT_EQ(r.exit_code, 2) << r.out;
}

TEST(DatasetPipeline, RecoveryBranchesStartOffTheRouteAndTheirLabelsTurnBackToIt) {
  const fs::path dir = tempDir("dataset_recovery");
  const fs::path data = dir / "data";
  auto r = runGnm({"dataset",
                   "collect",
                   "--generate",
                   "1",
                   "--world-size",
                   "10",
                   "--robots",
                   "vizbot",
                   "--out",
                   data.string(),
                   "--trajectories",
                   "2",
                   "--length",
                   "10",
                   "--recovery",
                   "6",
                   "--recovery-weight",
                   "2",
                   "--recovery-seconds",
                   "8",
                   "--test-fraction",
                   "0",
                   "--seed",
                   "5"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("recovery branches"), std::string::npos) << r.out;
  // Each branch is a trajectory of the <robot>_recovery dataset, with the drives' spacing; its
  // context (the first 6 frames) ends in the perturbed state, and the expert's waypoints from
  // there turn against the heading error: toward the route, where the goals lie.
  const std::string check =
      "import math, pickle, re, sys, yaml\n"
      "root = sys.argv[1]\n"
      "cfg = yaml.safe_load(open(root + '/data_config.yaml'))['datasets']\n"
      "drives, branches = cfg['vizbot'], cfg['vizbot_recovery']\n"
      "assert branches['metric_waypoint_spacing'] == drives['metric_waypoint_spacing']\n"
      "assert branches['weight'] == 2 and 'weight' not in drives, cfg\n"
      "assert branches['data_folder'] == 'vizbot', branches\n"
      "names = open(root + '/splits/vizbot_recovery/train/traj_names.txt').read().split()\n"
      "assert len(names) >= 6 and all(re.search('_r[0-9]+$', n) for n in names), names\n"
      "assert not set(names) & set(open(root + "
      "'/splits/vizbot/train/traj_names.txt').read().split())\n"
      "turned = back = 0\n"
      "for n in names:\n"
      "    d = root + '/vizbot/' + n\n"
      "    side = yaml.safe_load(open(d + '/gnm_traj.yaml'))\n"
      "    t = pickle.load(open(d + '/traj_data.pkl', 'rb'))\n"
      "    yaw, xy = t['yaw'], t['position']\n"
      "    if side['ended'] == 'collision':\n"
      "        continue\n"
      "    assert 5 + 8 * 4 - 2 <= len(yaw) <= 5 + 8 * 4 + 2, (n, len(yaw))  # lead-in, 8 s at 4 "
      "Hz\n"
      "    # The drive it branched from tracks the route (no steering noise here).\n"
      "    route = pickle.load(open(root + '/vizbot/' + n.rsplit('_r', 1)[0] + '/traj_data.pkl', "
      "'rb'))['position']\n"
      "    off = lambda p: min(math.dist(p, q) for q in route)\n"
      "    m = re.match(r'lateral ([-+.0-9]+) m', side['perturbation'])\n"
      "    if m:\n"
      "        assert off(xy[5]) > 0.5 * abs(float(m.group(1))), (n, off(xy[5]))\n"
      "    assert off(xy[-1]) < 0.25, (n, 'ends off the route', off(xy[-1]))\n"
      "    back += 1\n"
      "    m = re.match(r'(stopped, )?heading ([-+0-9]+) deg$', side['perturbation'])\n"
      "    if m and abs(float(m.group(2))) >= 30:\n"
      "        err = float(m.group(2))\n"
      "        turn = math.degrees(math.remainder(yaw[5 + 10] - yaw[5], 2 * math.pi))\n"
      "        turned += turn * err < 0\n"
      "assert back >= 6, back\n"
      "assert turned >= 1, 'no branch turned back'\n"
      "print('branches', len(names), 'back on the route', back, 'turned back', turned)\n";
  r = checkDataset(dir, check, data);
  EXPECT_EQ(r.exit_code, 0) << r.out;

  expectRefusedBeforeDriving(dir / "bad", {"--recovery", "-1"}, "--recovery");
}

TEST(DatasetPipeline, DaggerBranchesStartWhereTheModelDroveAndTheExpertLabelsThem) {
  const fs::path dir = tempDir("dataset_dagger");
  const fs::path data = dir / "data";
  const std::string model = sourcePath("examples/models/gnm_sim.yaml");
  auto r = runGnm({"dataset", "collect", "--generate", "1", "--world-size", "10", "--robots",
                   "vizbot", "--out", data.string(), "--trajectories", "1", "--length", "10",
                   "--recovery", "4", "--policy", model, "--test-fraction", "0", "--seed", "3"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  // The branches' contexts are the model's own drive: they start at its places along the
  // route, the last where its drive ended; the expert's drive from there labels them.
  const std::string check =
      "import pickle, re, sys, yaml\n"
      "root = sys.argv[1]\n"
      "cfg = yaml.safe_load(open(root + '/data_config.yaml'))['datasets']\n"
      "assert set(cfg) == {'vizbot', 'vizbot_dagger'}, cfg\n"
      "names = open(root + '/splits/vizbot_dagger/train/traj_names.txt').read().split()\n"
      "assert names and all(re.search('_d[0-9]+$', n) for n in names), names\n"
      "places = []\n"
      "for n in names:\n"
      "    side = yaml.safe_load(open(root + '/vizbot/' + n + '/gnm_traj.yaml'))\n"
      "    m = re.match(r'learner at ([.0-9]+) m, ([.0-9]+) m off the route', side['perturbation'])\n"
      "    assert m, side\n"
      "    places.append(float(m.group(1)))\n"
      "    t = pickle.load(open(root + '/vizbot/' + n + '/traj_data.pkl', 'rb'))\n"
      "    assert len(t['yaw']) == side['frames'] >= 20, (n, side)\n"
      "assert places == sorted(places), places\n"
      "print('dagger branches', len(names), places)\n";
  r = checkDataset(dir, check, data);
  EXPECT_EQ(r.exit_code, 0) << r.out;

  expectRefusedBeforeDriving(dir / "bad", {"--policy", model}, "--recovery");
  expectRefusedBeforeDriving(dir / "bad2",
                             {"--policy", (dir / "no_such.yaml").string(), "--recovery", "2"},
                             "no_such.yaml");
}

TEST(DatasetPipeline, CollectRefusesBadWorldsAndRobotsBeforeDriving) {
  const fs::path dir = tempDir("dataset_bad");
  writeFile(dir / "broken.ot", "not an octree");
  auto r = runGnm({"dataset", "collect", "--worlds", (dir / "broken.ot").string(), "--robots",
                   "locobot", "--out", (dir / "out").string()});
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("broken.ot"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir / "out" / "locobot"));
  r = runGnm({"dataset", "collect", "--generate", "2", "--robots", "no_such_robot", "--out",
              (dir / "out2").string()});
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("no_such_robot"), std::string::npos) << r.out;
  r = runGnm({"dataset", "collect", "--robots", "locobot", "--out", (dir / "out3").string()});
  EXPECT_EQ(r.exit_code, 2) << r.out;
}

}  // namespace
}  // namespace gnm::test
