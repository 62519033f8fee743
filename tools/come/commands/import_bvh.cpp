// `come import-bvh`: the Bandai Namco BVH datasets -> a HumanML3D-format text-to-motion dataset.
#include "come/command.hpp"
#include "come/import_options.hpp"
#include "come/skeleton/bandai_import.hpp"

namespace {

int runImportBvh(const std::vector<std::string>& argv) {
    const come::cli::Args args(argv, come::cli::withImportOptions({"input", "rig", "captions"}),
                               come::cli::withImportFlags({}));
    if (!args.positional().empty())
        throw come::cli::UsageError("unexpected argument '" + args.positional()[0] + "'");
    come::BandaiImportOptions options;
    come::cli::readImportOptions(args, options);
    options.input = args.str("input");
    options.rigMap = args.str("rig");
    options.captions = args.str("captions");
    return come::cli::printImportReport(come::importBandai(options), options);
}

}  // namespace

COME_COMMAND("import-bvh",
             "--input DIR --rig RIG.json --captions CAPTIONS.json --out DATASET_DIR [--jobs N] "
             "[--seed S] [--val 0.05] [--test 0.15] [--min-frames 40] [--window-frames 196] "
             "[--long-take-frames 392] [--no-mirror] [--overwrite] [--quiet]",
             "Bandai Namco BVH + labels -> HumanML3D-format dataset (features, texts, splits, "
             "Mean/Std)",
             runImportBvh);
