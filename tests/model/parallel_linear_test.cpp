#include "model/parallel_linear.hpp"

#include <ATen/Parallel.h>

#include "model_test_util.hpp"

using namespace come::model;
using namespace come::model::test;

namespace {

// Restores the intra-op thread count a test changed.
struct Threads {
    int saved = at::get_num_threads();
    explicit Threads(int n) { at::set_num_threads(n); }
    ~Threads() { at::set_num_threads(saved); }
};

}  // namespace

// The column blocks give torch::linear's values for the step's shapes, in inference mode and
// under no-grad, for widths that do and do not divide into the blocks.
TEST(ParallelLinear, ColumnBlocksGiveTheSameProduct) {
    torch::manual_seed(3);
    Threads two(2);
    struct Shape {
        std::vector<int64_t> x;
        int64_t out;
    };
    for (const Shape& s :
         {Shape{{2, 49, 256}, 768}, Shape{{2, 49, 1024}, 256}, Shape{{20, 256}, 18944},
          Shape{{3, 7, 33}, 40}, Shape{{1, 5}, 263}, Shape{{2, 700, 64}, 96}}) {
        const torch::Tensor x = torch::randn(s.x);
        const torch::Tensor w = torch::randn({s.out, s.x.back()}), b = torch::randn({s.out});
        const torch::Tensor expected = torch::linear(x, w, b);
        {
            c10::InferenceMode inference;
            const torch::Tensor y = linear(x, w, b);
            EXPECT_EQ(y.sizes(), expected.sizes());
            EXPECT_LT(maxAbsDiff(y, expected), 1e-4) << s.out;
        }
        torch::NoGradGuard noGrad;
        EXPECT_LT(maxAbsDiff(linear(x, w, b), expected), 1e-4) << s.out;
    }
}

// A non-contiguous input (a view of words or a slice of the tokens) and a layer's own weights.
TEST(ParallelLinear, ViewsAndModulesWork) {
    torch::manual_seed(4);
    Threads two(2);
    torch::nn::Linear layer(64, 128);
    const torch::Tensor x = torch::randn({3, 64, 10}).transpose(1, 2);  // (3, 10, 64), strided
    torch::NoGradGuard noGrad;
    EXPECT_LT(maxAbsDiff(linear(layer, x), layer(x)), 1e-5);
}

// With autograd on, the product records its gradient as torch::linear would.
TEST(ParallelLinear, GradientsFlowWhenAutogradIsOn) {
    torch::manual_seed(5);
    Threads two(2);
    const torch::Tensor w = torch::randn({96, 32}, torch::requires_grad());
    const torch::Tensor b = torch::randn({96}, torch::requires_grad());
    const torch::Tensor x = torch::randn({2, 9, 32});
    linear(x, w, b).pow(2).sum().backward();
    const torch::Tensor gw = w.grad().clone();
    w.grad().zero_();
    torch::linear(x, w, b).pow(2).sum().backward();
    EXPECT_LT(maxAbsDiff(gw, w.grad()), 1e-3);
}
