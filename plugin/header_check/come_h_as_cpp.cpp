// The public header compiled as C++ with every warning an error.
#include "come/come.h"

int comeHeaderCheckCpp() { return static_cast<int>(sizeof(come_generate_params)); }
