#pragma once
// The rows of the paper's ablation tables as configuration switches over a base configuration:
// Table 4 (MoCMAE) and Table 5 (ccDIT). Each row is a JSON merge patch on the stage's "model"
// section, so a row trains with exactly the base's budget, seed and every other setting.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace come::eval {

struct AblationRow {
    std::string id;    // folder and command-line name: "no_word"
    std::string name;  // the table's row label: "w/o word"
    nlohmann::json modelPatch;
    float guidanceScale = -1.0f;  // >= 0: sample this row with this CFG scale (the "w/o CFG" row)
};

// Table 4: MoCMAE, w/o TranBlock, w/o MMM, w/o CL, MoCMVAE, mask ratios, contrastive weights,
// and the symmetric MoCMAE* (Transformer blocks in the decoder).
const std::vector<AblationRow>& mocmaeAblationRows();
// Table 5: COME, w/o sentence, w/o word, w/o skip, w/o CFG, w/o zero-SNR, w/o Stable-Min-SNR,
// plain DiT block, epsilon and x0 targets. (The MMDiT block is not implemented.)
const std::vector<AblationRow>& ccditAblationRows();

// The rows named in `csv` ("full,no_word"), in the study's order; "all" or "" selects every row.
// Unknown names are an error listing the known ones.
std::vector<AblationRow> selectRows(const std::vector<AblationRow>& rows, const std::string& csv);

}  // namespace come::eval
