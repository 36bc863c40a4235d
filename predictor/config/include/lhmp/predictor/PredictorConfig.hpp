#pragma once
// YAML configuration of `lhmp predict` (docs/predictor.md): three sections, `predictor` (the
// PredictorOptions fields), `evaluation` (the EvaluationOptions fields) and `cvm` (CvmOptions).
// Every key is optional and defaults to the struct's in-class value; unknown keys are errors.

#include <string>

#include "lhmp/predictor/Evaluation.hpp"
#include "lhmp/predictor/Predictor.hpp"

namespace lhmp::io {
template <class S>
class Fields;
}

namespace lhmp::predictor {

struct PredictConfig {
  PredictorOptions predictor;
  EvaluationOptions evaluation;
  CvmOptions cvm;  ///< section `cvm`: noise of `--predictor cvm`
  /// Validates every section (and the horizons against the predictor).
  void validate() const;
  /// The three sections' keys (lhmp/io/ConfigBinding.hpp): the reader, toYaml and the JSON echo.
  static const io::Fields<PredictConfig>& fields();
};

/// Parses YAML text; `source` names the file in messages. Throws ParseError on malformed YAML, an
/// unknown key (listing the known ones) or a value of the wrong type, InvalidArgument on a value
/// breaking a rule; every message names source, line and key.
PredictConfig parsePredictConfig(const std::string& yaml_text, const std::string& source);

/// Reads and parses a config file. Throws IoError if it cannot be read.
PredictConfig loadPredictConfig(const std::string& path);

/// The effective config as YAML that parsePredictConfig reads back to the same values.
std::string toYaml(const PredictConfig& config);

}  // namespace lhmp::predictor
