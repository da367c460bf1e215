#pragma once

#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace gnm {

// A table of named parts of one kind (robot drivers, waypoint controllers, teleop sources, world
// styles). Each part adds itself from its own file through a registration function; the
// table's owner calls those once, at first use, so a name added twice fails as soon as any
// command asks for the table (the CLI asks for every table at start-up). Lookups keep the
// order of registration, which is the order names are listed to users.
template <typename Entry>
class Registry {
 public:
  // `kind` names the parts in messages: "driver", "controller", ...
  explicit Registry(std::string kind) : kind_(std::move(kind)) {}

  // std::logic_error when the name is taken: two parts claiming one name is a build mistake.
  void add(const std::string& name, Entry entry) {
    if (name.empty()) throw std::logic_error(kind_ + " registered without a name");
    if (!entries_.emplace(name, std::move(entry)).second)
      throw std::logic_error(kind_ + " '" + name + "' is registered twice");
    names_.push_back(name);
  }

  // The entry, or nullptr when no part has that name.
  const Entry* find(const std::string& name) const {
    const auto it = entries_.find(name);
    return it == entries_.end() ? nullptr : &it->second;
  }

  const std::vector<std::string>& names() const { return names_; }
  const std::string& kind() const { return kind_; }

  // "a, b or c": the names as a message lists them.
  std::string listed(const std::string& last_separator = " or ") const {
    std::string out;
    for (std::size_t i = 0; i < names_.size(); ++i) {
      if (i > 0) out += i + 1 == names_.size() ? last_separator : ", ";
      out += names_[i];
    }
    return out;
  }

 private:
  std::string kind_;
  std::map<std::string, Entry> entries_;
  std::vector<std::string> names_;
};

}  // namespace gnm
