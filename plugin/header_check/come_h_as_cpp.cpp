// The public headers compiled as C++ with every warning an error, and the structs' layout.
#include "come/come.h"
#include "come/come.hpp"

#define COME_LAYOUT_CHECK(name, condition) static_assert(condition, #name)
#include "layout_checks.h"

int comeHeaderCheckCpp() {
    return static_cast<int>(sizeof(come_generate_params));
}
