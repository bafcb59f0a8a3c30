// Every fault kind, in the order they are listed and suggested.
#pragma once

#include <string>
#include <vector>

#include "fault_kind.h"

namespace lauv::bridge {

const std::vector<const FaultKind*>& fault_kinds();
const FaultKind* find_fault_kind(const std::string& name);  // nullptr if none
// A one-line description of every kind, for `lauv-hil faults --list` style output.
std::string describe_fault_kinds();

}  // namespace lauv::bridge
