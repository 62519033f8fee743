// A child process for the crash-safety and distributed tests: trains the tiny task into a run
// folder with the options given, prints "ready" once the first step runs, and writes each
// rank's final weights to RUN/final-rank<R>.safetensors.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <string>

#include "tiny_task.hpp"

int main(int argc, char** argv) {
    try {
        std::string run;
        come::train::TrainConfig config;
        config.progress = false;
        config.threads = 1;
        config.warmupSteps = 5;
        config.lr = 3e-3;
        config.logEvery = 1;
        config.valEvery = 0;
        int64_t width = 32;
        double dropout = 0.0;
        bool resume = false;
        for (int i = 1; i < argc; ++i) {
            const std::string a = argv[i];
            auto next = [&]() -> std::string {
                if (i + 1 >= argc) throw std::runtime_error("missing value after " + a);
                return argv[++i];
            };
            if (a == "--run")
                run = next();
            else if (a == "--steps")
                config.steps = std::stoll(next());
            else if (a == "--batch")
                config.batchSize = std::stoll(next());
            else if (a == "--checkpoint-every")
                config.checkpointEvery = std::stoll(next());
            else if (a == "--keep")
                config.keepCheckpoints = std::stoi(next());
            else if (a == "--width")
                width = std::stoll(next());
            else if (a == "--dropout")
                dropout = std::stod(next());
            else if (a == "--ema")
                config.emaDecay = std::stod(next());
            else if (a == "--resume")
                resume = true;
            else
                throw std::runtime_error("unknown option " + a);
        }
        if (run.empty()) throw std::runtime_error("--run is required");
        come::test::TinyTask task(width, dropout);
        come::train::Trainer trainer(config, *task.net, run);
        bool announced = false;
        task.attach(trainer, [&](const come::train::StepContext&) {
            if (!announced) {
                std::printf("ready\n");
                std::fflush(stdout);
                announced = true;
            }
        });
        const auto result = trainer.run({resume, -1});
        come::saveTensors(
            std::filesystem::path(run) /
                ("final-rank" + std::to_string(trainer.distributed().rank()) + ".safetensors"),
            trainer.modelTensors(false));
        std::printf("done %lld %lld\n", static_cast<long long>(result.startStep),
                    static_cast<long long>(result.endStep));
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "train_worker: %s\n", e.what());
        return 1;
    }
}
