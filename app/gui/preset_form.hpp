#pragma once
// The preset editor: a form built from presets/schema.json (typed fields with their ranges,
// defaults, units and the meanings from docs/presets.md as tooltips) in a tab beside the raw JSON, kept in
// sync both ways. Validation is the real parser (app/preset.cpp, parse_preset): its message
// "file: /json/path: expected ..." is shown at the field of that path (and its group), and JSON
// syntax errors at their line in the raw text. Nothing typed is dropped: a value the form
// cannot type (a word in a number field) goes into the JSON as it is and the parser names it.
#include <QWidget>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "app/preset.hpp"

class QPlainTextEdit;
class QLabel;
class QTimer;
class QFormLayout;
class QGroupBox;
class QTabWidget;

namespace granbend::gui {

class PresetForm : public QWidget {
  Q_OBJECT

 public:
  explicit PresetForm(QWidget* parent = nullptr);

  /// Replaces the document (e.g. a file's text); `source` names it in messages and anchors
  /// relative paths (import_csv).
  void set_text(const QString& text, const QString& source);
  QString text() const;
  const QString& source() const { return source_; }
  void set_source(const QString& source) { source_ = source; }
  bool modified() const { return modified_; }
  void set_modified(bool m);

  /// Validates the current text now; the parsed preset, or nothing (the errors are shown).
  std::optional<Preset> validate();
  /// The last validation's error ("" when valid) and the JSON path it names ("" when none).
  const QString& error() const { return error_; }
  const QString& error_path() const { return error_path_; }
  /// The JSON paths of the form's fields, e.g. "/assembly/count".
  std::vector<std::string> field_paths() const;
  /// Sets a field as the user would type it (tests); returns false for an unknown path.
  bool set_field_text(const std::string& path, const QString& text);
  /// The widget of a field (tests, focus).
  QWidget* field_widget(const std::string& path) const;

 Q_SIGNALS:
  void validated(bool ok, const QString& message);
  void modified_changed(bool modified);

 private:
  struct Field {
    std::string path;        // "/assembly/count"
    std::string type;        // boolean, integer, number, string, array, enum
    nlohmann::json schema;
    QWidget* editor = nullptr;
    QLabel* error = nullptr;
    QGroupBox* group = nullptr;
  };
  void build(const nlohmann::json& schema);
  void build_object(const nlohmann::json& schema, const std::string& path, QFormLayout* layout, QGroupBox* group);
  void form_changed();
  void raw_changed();
  void sync_form_from_doc();
  void show_error(const QString& message);
  void clear_errors();
  nlohmann::json field_value(const Field& f, bool* present) const;

  std::vector<Field> fields_;
  std::map<std::string, QGroupBox*> groups_;
  std::map<std::string, std::pair<std::string, std::string>> docs_;  // path -> (default, meaning)
  QPlainTextEdit* raw_ = nullptr;
  QTabWidget* tabs_ = nullptr;  // "Form" and "Raw JSON"
  QLabel* raw_error_ = nullptr;
  QTimer* raw_timer_ = nullptr;
  QTimer* validate_timer_ = nullptr;
  nlohmann::json doc_ = nlohmann::json::object();
  QString source_ = "untitled.json";
  QString error_, error_path_;
  bool syncing_ = false;
  bool modified_ = false;
};

}  // namespace granbend::gui
