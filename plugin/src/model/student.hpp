#pragma once
// A consistency-distilled student of a ccDIT (diffusion/lcm, `come train lcm`): the ccDIT's
// configuration with the guidance scale as an input, started from the teacher's weights.
#include "model/ccdit.hpp"

namespace come::model {

// The teacher's configuration with guidanceInput set.
CcditConfig studentConfig(const CcditConfig& teacher);

// A student with the teacher's weights under the same names, on its device and in its dtype;
// the guidance input as built (zero output), so it starts as the teacher's conditional branch.
Ccdit makeStudent(const Ccdit& teacher);

}  // namespace come::model
