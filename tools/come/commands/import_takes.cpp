// `come import`: a folder of takes (BVH, FBX, GLB, glTF, COLLADA; any rig) and a captions table
// -> a HumanML3D-format text-to-motion dataset.
#include "come/command.hpp"
#include "come/import_options.hpp"
#include "come/skeleton/motion_file.hpp"
#include "come/skeleton/takes_import.hpp"

namespace {

int runImport(const std::vector<std::string>& argv) {
    const come::cli::Args args(
        argv,
        come::cli::withImportOptions({"takes", "captions", "joint-map", "lexicon", "up-axis"}),
        come::cli::withImportFlags({}));
    if (!args.positional().empty())
        throw come::cli::UsageError("unexpected argument '" + args.positional()[0] + "'");
    come::TakesImportOptions options;
    come::cli::readImportOptions(args, options);
    options.input = args.str("takes");
    options.captions = args.str("captions");
    options.jointMap = args.str("joint-map", "");
    options.lexicon = args.str("lexicon", "");
    options.upAxis = args.str("up-axis", "");
    if (!options.upAxis.empty() && !come::isUpAxisName(options.upAxis))
        throw come::cli::UsageError("--up-axis must be one of +Y, -Y, +Z, -Z, +X, -X");
    return come::cli::printImportReport(come::importTakeFolder(options), options);
}

}  // namespace

COME_COMMAND("import",
             "--takes DIR --captions CAPTIONS.csv|.json --out DATASET_DIR [--joint-map MAP.json] "
             "[--lexicon CAPTION_TABLE.json] [--up-axis +Y|+Z|-Z|+X|-X|-Y] [--jobs N] [--seed S] "
             "[--val 0.05] [--test 0.15] "
             "[--min-frames 40] [--window-frames 196] [--long-take-frames 392] [--no-mirror] "
             "[--overwrite] [--quiet]",
             "a folder of takes of any rig (BVH, FBX, GLB) + a captions table -> HumanML3D-format "
             "dataset",
             runImport);
