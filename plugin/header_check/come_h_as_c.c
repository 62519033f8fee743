/* Compiled as strict C99 with every warning an error: the public header must stay plain C, and
 * its structs keep their published layout. */
#include "come/come.h"

/* C99 has no _Static_assert: an array of negative size fails the build instead. */
#define COME_LAYOUT_CHECK(name, condition) \
    typedef char come_layout_check_##name[(condition) ? 1 : -1]
#include "layout_checks.h"

int come_header_check_c(void) {
    come_generate_params params;
    come_generate_params_v1 v1 = come_generate_default_params();
    come_generate_params_init(&params, (uint32_t)sizeof params);
    return (int)params.struct_size + (int)v1.struct_size + COME_ABI_VERSION;
}
