#include "preset_form.hpp"

#include <QComboBox>
#include <QFile>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QPlainTextEdit>
#include <QRegularExpression>
#include <QScrollArea>
#include <QScrollBar>
#include <QTabWidget>
#include <QTextBlock>
#include <QTimer>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <limits>
#include <sstream>

#include "app/json_reader.hpp"
#include "app/preset_docs.hpp"
#include "engine/input_error.hpp"

namespace granbend::gui {

using json = nlohmann::json;

namespace {

QString read_resource(const QString& name) {
  QFile f(name);
  if (!f.open(QIODevice::ReadOnly)) return {};
  return QString::fromUtf8(f.readAll());
}

QString unit_of(const std::string& path) { return QString::fromStdString(preset_key_unit(path)); }

// A schema bound as a person reads it: the seed's maximum 9223372036854775807 as 2^63 - 1, and
// 10000000 as 1e7.
QString bound_text(const json& v) {
  const bool whole_float = v.is_number_float() && std::abs(v.get<double>()) < 9e18 &&
                           v.get<double>() == std::floor(v.get<double>());
  if (v.is_number_integer() || whole_float) {
    const auto i = v.is_number_integer() ? v.get<std::int64_t>() : static_cast<std::int64_t>(v.get<double>());
    if (i == std::numeric_limits<std::int64_t>::max()) return "2^63 - 1";
    if (std::abs(i) >= 1'000'000) {
      int e = 0;
      std::int64_t m = i;
      while (m % 10 == 0) m /= 10, ++e;
      if (e >= 6) return QString("%1e%2").arg(m).arg(e);
    }
  }
  return QString::fromStdString(v.dump());
}

json parse_loose(const QString& text) {
  // What the user typed: JSON where it parses (numbers, true/false, arrays), else the string.
  const std::string s = text.trimmed().toStdString();
  json v = json::parse(s, nullptr, false);
  if (!v.is_discarded()) return v;
  return s;
}

std::string to_field_text(const json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_array()) {
    std::string out;
    for (const json& x : v) out += (out.empty() ? "" : ", ") + (x.is_string() ? x.get<std::string>() : x.dump());
    return out;
  }
  return v.dump();
}

json* find_path(json& doc, const std::string& path, bool create) {
  json* at = &doc;
  std::stringstream ss(path.substr(1));
  std::string part;
  while (std::getline(ss, part, '/')) {
    if (!at->is_object()) {
      if (!create) return nullptr;
      *at = json::object();
    }
    if (!at->contains(part)) {
      if (!create) return nullptr;
      (*at)[part] = json::object();
    }
    at = &(*at)[part];
  }
  return at;
}

void erase_path(json& doc, const std::string& path) {
  const auto slash = path.rfind('/');
  const std::string parent = path.substr(0, slash), key = path.substr(slash + 1);
  json* p = parent.empty() ? &doc : find_path(doc, parent, false);
  if (p == nullptr || !p->is_object()) return;
  p->erase(key);
  if (p->empty() && !parent.empty()) erase_path(doc, parent);  // no empty objects left behind
}

const char* kErrorStyle = "border: 2px solid #d62728; background: #fff0f0;";

}  // namespace

PresetForm::PresetForm(QWidget* parent) : QWidget(parent) {
  for (const auto& [path, doc] : parse_preset_docs(read_resource(":/granbend/docs/presets.md").toStdString()))
    docs_[path] = {doc.default_text, doc.meaning};
  // The form and the raw JSON are tabs of the dock: side by side, both were truncated in a dock
  // of a sensible width (docs/images/gui.png at 1600 x 1000).
  tabs_ = new QTabWidget(this);
  auto* scroll = new QScrollArea;
  scroll->setWidgetResizable(true);
  auto* form_host = new QWidget;
  auto* form_box = new QVBoxLayout(form_host);
  form_box->setContentsMargins(4, 4, 4, 4);
  scroll->setWidget(form_host);

  auto* raw_host = new QWidget;
  auto* raw_box = new QVBoxLayout(raw_host);
  raw_box->setContentsMargins(0, 0, 0, 0);
  auto* raw_title = new QLabel("<b>Raw JSON</b> (kept in sync with the form)");
  raw_ = new QPlainTextEdit;
  QFont mono("Monospace");
  mono.setStyleHint(QFont::TypeWriter);
  raw_->setFont(mono);
  raw_->setLineWrapMode(QPlainTextEdit::NoWrap);
  raw_error_ = new QLabel;
  raw_error_->setWordWrap(true);
  raw_error_->setStyleSheet("color: #b00;");
  raw_error_->hide();
  raw_box->addWidget(raw_title);
  raw_box->addWidget(raw_, 1);
  raw_box->addWidget(raw_error_);
  tabs_->addTab(scroll, "Form");
  tabs_->addTab(raw_host, "Raw JSON");
  auto* outer = new QVBoxLayout(this);
  outer->setContentsMargins(0, 0, 0, 0);
  outer->addWidget(tabs_);

  const json schema = json::parse(read_resource(":/granbend/presets/schema.json").toStdString(), nullptr, false);
  if (!schema.is_discarded()) {
    auto* top = new QGroupBox("preset");
    auto* layout = new QFormLayout(top);
    groups_[""] = top;
    form_box->addWidget(top);
    build_object(schema, "", layout, top);
    // Nested objects become their own groups, in schema order.
    std::function<void(const json&, const std::string&)> nested = [&](const json& s, const std::string& path) {
      for (auto it = s["properties"].begin(); it != s["properties"].end(); ++it) {
        if (it.value().value("type", "") != "object") continue;
        const std::string p = path + "/" + it.key();
        auto* box = new QGroupBox(QString::fromStdString(p.substr(1)));
        box->setToolTip(QString::fromStdString(it.value().value("description", "")));
        auto* l = new QFormLayout(box);
        groups_[p] = box;
        form_box->addWidget(box);
        build_object(it.value(), p, l, box);
        if (l->rowCount() == 0) box->hide();
        nested(it.value(), p);
      }
    };
    nested(schema, "");
  }
  form_box->addStretch(1);
  // Wide enough for every label and field without a horizontal scroll bar.
  scroll->setMinimumWidth(form_host->sizeHint().width() + scroll->verticalScrollBar()->sizeHint().width() +
                          2 * scroll->frameWidth());
  scroll->setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff);

  raw_timer_ = new QTimer(this);
  raw_timer_->setSingleShot(true);
  raw_timer_->setInterval(350);
  connect(raw_timer_, &QTimer::timeout, this, &PresetForm::raw_changed);
  connect(raw_, &QPlainTextEdit::textChanged, this, [this] {
    if (syncing_) return;
    set_modified(true);
    raw_timer_->start();
  });
  validate_timer_ = new QTimer(this);
  validate_timer_->setSingleShot(true);
  validate_timer_->setInterval(150);
  connect(validate_timer_, &QTimer::timeout, this, [this] { validate(); });
}

void PresetForm::build_object(const json& schema, const std::string& path, QFormLayout* layout, QGroupBox* group) {
  if (!schema.contains("properties")) return;
  for (auto it = schema["properties"].begin(); it != schema["properties"].end(); ++it) {
    const json& s = it.value();
    const std::string p = path + "/" + it.key();
    std::string type = s.contains("enum") ? "enum" : s.value("type", "string");
    if (type == "object") continue;
    Field f{p, type, s, nullptr, nullptr, group};
    // Tooltip: the docs' meaning, the schema's description, default, range, unit.
    QStringList tip;
    const auto doc = docs_.find(p);
    // The schema's description is the docs' meaning with its unit (tests/test_presets.cpp).
    if (!s.value("description", "").empty())
      tip << QString::fromStdString(s["description"].get<std::string>());
    else if (doc != docs_.end() && !doc->second.second.empty())
      tip << QString::fromStdString(doc->second.second);
    QString range;
    if (s.contains("minimum") || s.contains("exclusiveMinimum") || s.contains("maximum")) {
      const QString lo = s.contains("minimum")            ? "[" + bound_text(s["minimum"])
                         : s.contains("exclusiveMinimum") ? "(" + bound_text(s["exclusiveMinimum"])
                                                          : "(-inf";
      const QString hi = s.contains("maximum") ? bound_text(s["maximum"]) + "]" : "inf)";
      range = lo + ", " + hi;
    }
    QString def = s.contains("default") ? QString::fromStdString(to_field_text(s["default"])) : QString();
    if (doc != docs_.end() && def.isEmpty()) def = QString::fromStdString(doc->second.first);
    const QString unit = unit_of(p);
    tip << QString("key %1; %2%3%4")
               .arg(QString::fromStdString(p), type == "enum" ? "one of the choices" : QString::fromStdString(type),
                    range.isEmpty() ? QString() : "; range " + range, def.isEmpty() ? QString() : "; default " + def);
    if (!unit.isEmpty()) tip << "unit: " + unit;
    QWidget* editor = nullptr;
    if (type == "boolean" || type == "enum") {
      auto* combo = new QComboBox;
      combo->addItem(def.isEmpty() ? "(default)" : "(default: " + def + ")");
      if (type == "boolean") {
        combo->addItems({"true", "false"});
      } else {
        for (const json& c : s["enum"]) combo->addItem(QString::fromStdString(c.get<std::string>()));
      }
      connect(combo, &QComboBox::currentIndexChanged, this, &PresetForm::form_changed);
      editor = combo;
    } else {
      auto* line = new QLineEdit;
      line->setPlaceholderText(def.isEmpty() ? "(none)" : def);
      if (type == "array") line->setPlaceholderText(line->placeholderText() + "   (comma separated)");
      connect(line, &QLineEdit::textEdited, this, &PresetForm::form_changed);
      editor = line;
    }
    editor->setToolTip(tip.join("\n"));
    editor->setObjectName(QString::fromStdString(p));
    auto* row = new QWidget;
    auto* row_box = new QVBoxLayout(row);
    row_box->setContentsMargins(0, 0, 0, 0);
    row_box->setSpacing(1);
    auto* line_box = new QHBoxLayout;
    line_box->addWidget(editor, 1);
    if (!unit.isEmpty() || !range.isEmpty()) {
      auto* hint = new QLabel(QString("<span style='color:#667'>%1 %2</span>").arg(range, unit.isEmpty() ? "" : "[" + unit + "]"));
      hint->setToolTip(editor->toolTip());
      line_box->addWidget(hint);
    }
    row_box->addLayout(line_box);
    f.error = new QLabel;
    f.error->setWordWrap(true);
    f.error->setStyleSheet("color: #b00;");
    f.error->hide();
    row_box->addWidget(f.error);
    auto* label = new QLabel(QString::fromStdString(it.key()));
    label->setToolTip(editor->toolTip());
    layout->addRow(label, row);
    f.editor = editor;
    fields_.push_back(f);
  }
}

json PresetForm::field_value(const Field& f, bool* present) const {
  *present = false;
  if (auto* combo = qobject_cast<QComboBox*>(f.editor)) {
    if (combo->currentIndex() <= 0) return {};
    *present = true;
    if (f.type == "boolean") return combo->currentText() == "true";
    return combo->currentText().toStdString();
  }
  auto* line = qobject_cast<QLineEdit*>(f.editor);
  const QString t = line->text().trimmed();
  if (t.isEmpty()) return {};
  *present = true;
  if (f.type == "string") return t.toStdString();
  if (f.type == "array") {
    json v = json::parse("[" + t.toStdString() + "]", nullptr, false);
    if (!v.is_discarded()) return v;
    // Words: an array of strings (e.g. probe kinds typed without quotes).
    json words = json::array();
    for (const QString& w : t.split(QRegularExpression("[,\\s]+"), Qt::SkipEmptyParts)) words.push_back(w.toStdString());
    return words;
  }
  return parse_loose(t);
}

void PresetForm::form_changed() {
  if (syncing_) return;
  for (const Field& f : fields_) {
    bool present = false;
    json v = field_value(f, &present);
    if (present)
      *find_path(doc_, f.path, true) = v;
    else if (find_path(doc_, f.path, false) != nullptr)
      erase_path(doc_, f.path);
  }
  syncing_ = true;
  raw_->setPlainText(QString::fromStdString(doc_.dump(2)) + "\n");
  syncing_ = false;
  raw_error_->hide();
  set_modified(true);
  validate_timer_->start();
}

void PresetForm::raw_changed() {
  const std::string text = raw_->toPlainText().toStdString();
  json v;
  if (const auto deep = json_nested_too_deep(text)) {
    // Before any value is built: copying or dumping one that deep overflowed the stack.
    const QString at = QString::fromStdString(deep->size() > 80 ? deep->substr(0, 60) + "/..." : *deep);
    const QString msg = QString("%1: %2: expected at most %3 levels of nested arrays and objects, got deeper")
                            .arg(source_, at).arg(kMaxJsonDepth);
    raw_error_->setText(msg);
    raw_error_->show();
    tabs_->setCurrentIndex(1);
    tabs_->setTabText(1, "Raw JSON (error)");
    raw_->setExtraSelections({});
    error_ = msg;
    error_path_.clear();
    Q_EMIT validated(false, msg);
    return;  // the form keeps its values
  }
  try {
    v = json::parse(text);
  } catch (const json::exception& e) {
    // Show where: line and column of the byte the parser stopped at. Not only parse_error: a
    // number beyond double range (1e999) is an out_of_range, and an exception escaping this slot
    // would terminate the GUI.
    const auto* pe = dynamic_cast<const json::parse_error*>(&e);
    const std::size_t byte = pe != nullptr ? pe->byte : 0;
    int line = 1, col = 1;
    for (std::size_t i = 0; i + 1 < byte && i < text.size(); ++i) {
      if (text[i] == '\n') ++line, col = 1;
      else ++col;
    }
    const QString msg = QString("%1: line %2, column %3: not valid JSON (%4)")
                            .arg(source_).arg(line).arg(col).arg(QString::fromStdString(e.what()));
    raw_error_->setText(msg);
    raw_error_->show();
    tabs_->setCurrentIndex(1);  // the marked line is in the raw text
    tabs_->setTabText(1, "Raw JSON (error)");
    QTextEdit::ExtraSelection sel;
    sel.format.setBackground(QColor(255, 220, 220));
    sel.format.setProperty(QTextFormat::FullWidthSelection, true);
    sel.cursor = QTextCursor(raw_->document()->findBlockByLineNumber(line - 1));
    raw_->setExtraSelections({sel});
    error_ = msg;
    error_path_.clear();
    Q_EMIT validated(false, msg);
    return;  // the form keeps its values; nothing is overwritten
  }
  raw_->setExtraSelections({});
  raw_error_->hide();
  tabs_->setTabText(1, "Raw JSON");
  doc_ = v;
  sync_form_from_doc();
  validate();
}

void PresetForm::sync_form_from_doc() {
  syncing_ = true;
  for (const Field& f : fields_) {
    json* v = doc_.is_object() ? find_path(doc_, f.path, false) : nullptr;
    if (auto* combo = qobject_cast<QComboBox*>(f.editor)) {
      int index = 0;
      if (v != nullptr) {
        const QString t = QString::fromStdString(v->is_string() ? v->get<std::string>() : v->dump());
        index = combo->findText(t);
        if (index < 0) {  // a value the schema does not list: keep it visible, the parser names it
          combo->addItem(t);
          index = combo->count() - 1;
        }
      }
      combo->setCurrentIndex(index);
    } else if (auto* line = qobject_cast<QLineEdit*>(f.editor)) {
      line->setText(v != nullptr ? QString::fromStdString(to_field_text(*v)) : QString());
    }
  }
  syncing_ = false;
}

void PresetForm::set_text(const QString& text, const QString& source) {
  source_ = source;
  syncing_ = true;
  raw_->setPlainText(text);
  syncing_ = false;
  raw_changed();
  set_modified(false);
}

QString PresetForm::text() const { return raw_->toPlainText(); }

void PresetForm::set_modified(bool m) {
  if (m == modified_) return;
  modified_ = m;
  Q_EMIT modified_changed(m);
}

void PresetForm::clear_errors() {
  for (Field& f : fields_) {
    f.editor->setStyleSheet("");
    f.error->hide();
  }
  for (auto& [p, g] : groups_) g->setStyleSheet("");
}

void PresetForm::show_error(const QString& message) {
  clear_errors();
  error_ = message;
  error_path_.clear();
  if (message.isEmpty()) return;
  // "<source>: /json/path: expected ...": the path is what follows the source.
  QString rest = message.startsWith(source_ + ": ") ? message.mid(source_.size() + 2) : message;
  if (!rest.startsWith('/')) {
    const qsizetype at = rest.indexOf(": /");
    if (at >= 0) rest = rest.mid(at + 2);
  }
  if (!rest.startsWith('/')) return;
  std::string path = rest.section(": ", 0, 0).toStdString();
  error_path_ = QString::fromStdString(path);
  const QString what = rest.section(": ", 1);
  // The field of that path, or of its parent (array items), or the group.
  for (std::string p = path; !p.empty(); p = p.substr(0, p.rfind('/'))) {
    for (Field& f : fields_) {
      if (f.path != p) continue;
      f.editor->setStyleSheet(kErrorStyle);
      f.error->setText(what);
      f.error->show();
      if (f.group) f.group->setStyleSheet("QGroupBox { color: #b00; }");
      return;
    }
    auto g = groups_.find(p);
    if (g != groups_.end()) {
      g->second->setStyleSheet("QGroupBox { border: 2px solid #d62728; color: #b00; }");
      g->second->setToolTip(what);
      return;
    }
  }
  if (!groups_.empty()) groups_[""]->setStyleSheet("QGroupBox { border: 2px solid #d62728; color: #b00; }");
}

std::optional<Preset> PresetForm::validate() {
  const std::string text = raw_->toPlainText().toStdString();
  try {
    Preset p = parse_preset(text, source_.toStdString());
    show_error({});
    Q_EMIT validated(true, {});
    return p;
  } catch (const InputError& e) {
    const QString msg = QString::fromUtf8(e.what());
    show_error(msg);
    Q_EMIT validated(false, msg);
  } catch (const std::exception& e) {
    const QString msg = source_ + ": " + QString::fromUtf8(e.what());
    show_error(msg);
    Q_EMIT validated(false, msg);
  }
  return std::nullopt;
}

std::vector<std::string> PresetForm::field_paths() const {
  std::vector<std::string> out;
  for (const Field& f : fields_) out.push_back(f.path);
  return out;
}

QWidget* PresetForm::field_widget(const std::string& path) const {
  for (const Field& f : fields_)
    if (f.path == path) return f.editor;
  return nullptr;
}

bool PresetForm::set_field_text(const std::string& path, const QString& text) {
  for (const Field& f : fields_) {
    if (f.path != path) continue;
    if (auto* combo = qobject_cast<QComboBox*>(f.editor)) {
      const int i = combo->findText(text);
      combo->setCurrentIndex(i < 0 ? 0 : i);
    } else if (auto* line = qobject_cast<QLineEdit*>(f.editor)) {
      line->setText(text);
      form_changed();
    }
    return true;
  }
  return false;
}

}  // namespace granbend::gui
