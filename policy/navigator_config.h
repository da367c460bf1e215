#pragma once

#include <string>

#include "core/config_node.h"
#include "policy/navigator.h"

namespace gnm {

// A navigator file (gnm-navigator/1): the recipe to start from (gnm: NavigatorOptions' defaults,
// authors: NavigatorOptions::authors()), then any of its options by name, in sections for the
// localiser (localizer:), the goal photo check (goal:) and the view geometry (views:).
// Unknown keys and values out of range are ConfigErrors naming file:line and the key.
// examples/navigator/default.yaml lists every key with its default.
NavigatorOptions navigatorOptionsFromNode(const ConfigNode& root);
NavigatorOptions loadNavigatorOptions(const std::string& path);

}  // namespace gnm
