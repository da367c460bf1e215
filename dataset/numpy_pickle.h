#pragma once

#include <string>
#include <utility>
#include <vector>

namespace gnm {

// A float64 array for a pickled dict of NumPy arrays.
struct PickleArray {
  std::vector<std::size_t> shape;
  std::vector<double> data;  // C order
};

// Writes a Python pickle (protocol 3) of {name: numpy.ndarray(float64)} that pickle.load and
// NumPy read back as real arrays, as the authors' dataset loaders expect of traj_data.pkl. The
// arrays are built the way NumPy pickles them itself (numpy.core.multiarray._reconstruct, then
// __setstate__ with dtype '<f8'), so no Python is needed to write a dataset.
std::string pickleArrayDict(const std::vector<std::pair<std::string, PickleArray>>& arrays);
void writeNumpyPickle(const std::string& path,
                      const std::vector<std::pair<std::string, PickleArray>>& arrays);

}  // namespace gnm
