// The public headers compiled as C++ with every warning an error.
#include "come/come.h"
#include "come/come.hpp"

int comeHeaderCheckCpp() { return static_cast<int>(sizeof(come_generate_params)); }
