/* Compiled as strict C99 with every warning an error: the public header must stay plain C. */
#include "come/come.h"

int come_header_check_c(void) {
    come_generate_params params = come_generate_default_params();
    return (int)params.struct_size + COME_ABI_VERSION;
}
