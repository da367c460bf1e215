#include "dataset/numpy_pickle.h"

#include <gtest/gtest.h>

#include "tests/support/run_gnm.h"

namespace gnm {
namespace {

TEST(NumpyPickle, PythonReadsRealNumpyArrays) {
  const auto dir = test::tempDir("numpy_pickle");
  const std::string file = (dir / "traj_data.pkl").string();
  writeNumpyPickle(file, {{"position", {{3, 2}, {0.0, 0.5, 1.25, -2.0, 1e-300, 3.0}}},
                          {"yaw", {{3}, {0.1, -3.14159, 2.5}}}});
  const std::string check =
      "import pickle, numpy as np\n"
      "d = pickle.load(open('" +
      file +
      "', 'rb'))\n"
      "assert sorted(d) == ['position', 'yaw'], d.keys()\n"
      "p, y = d['position'], d['yaw']\n"
      "assert isinstance(p, np.ndarray) and p.dtype == np.float64 and p.shape == (3, 2)\n"
      "assert y.shape == (3,) and y[1] == -3.14159\n"
      "assert p[1, 0] == 1.25 and p[2, 0] == 1e-300 and p[1:, 1].tolist() == [-2.0, 3.0]\n"
      "print('ok')\n";
  test::writeFile(dir / "check.py", check);
  const auto r = test::runCommand(test::shellQuote(GNM_PYTHON) + " " + (dir / "check.py").string());
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("ok"), std::string::npos);
}

TEST(NumpyPickle, LongArraysAndEmptyDict) {
  PickleArray a{{1000}, std::vector<double>(1000, 2.0)};
  const std::string s = pickleArrayDict({{"x", a}});
  EXPECT_GT(s.size(), 8000u);
  EXPECT_EQ(pickleArrayDict({}), std::string("\x80\x03}.", 4));
  EXPECT_THROW(pickleArrayDict({{"bad", {{2, 2}, {1.0}}}}), std::invalid_argument);
}

}  // namespace
}  // namespace gnm
