#pragma once
// A pretrained sentence-transformers encoder (all-MiniLM-L6-v2: BERT, 6 layers x 384) as a
// TextEncoder. Reads the model's own folder (tools/text/fetch_sentence_encoder.py writes it):
// vocab.txt, config.json, model.safetensors, sentence_bert_config.json (max_seq_length),
// modules.json and 1_Pooling/config.json (only Transformer -> mean Pooling -> Normalize is
// accepted, the pipeline this class computes).
//   words    the last layer's token states, [CLS] and [SEP] included, zero at padding;
//   sentence the mean of the real tokens' states, L2-normalised (sentence-transformers' encode);
//   unknownWords  per prompt, the words (lowercased, accents stripped, as the tokenizer split
//            them) that became [UNK].
// Prompts longer than max_seq_length tokens are truncated, as the reference does.
#include <filesystem>
#include <memory>

#include "text/bert_model.hpp"
#include "text/bert_tokenizer.hpp"
#include "text/text_encoder.hpp"

namespace come::text {

class SentenceEncoder : public TextEncoder {
  public:
    SentenceEncoder(BertTokenizer tokenizer, BertModel model, int64_t maxSeqLength);
    // Loads the folder described above; throws naming the file and field at fault.
    static std::unique_ptr<SentenceEncoder> load(const std::filesystem::path& modelDir);

    TextEncoding encode(const std::vector<std::string>& prompts) const override;
    int64_t sentenceDim() const override { return model_->config().hidden; }
    int64_t wordDim() const override { return model_->config().hidden; }
    int64_t maxWords() const override { return maxSeqLength_; }

    const BertTokenizer& tokenizer() const { return tokenizer_; }

  private:
    BertTokenizer tokenizer_;
    BertModel model_;
    int64_t maxSeqLength_;
};

}  // namespace come::text
