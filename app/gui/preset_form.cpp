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
#include <functional>
#include <sstream>

#include "engine/input_error.hpp"

namespace granbend::gui {

using json = nlohmann::json;

namespace {

QString read_resource(const QString& name) {
  QFile f(name);
  if (!f.open(QIODevice::ReadOnly)) return {};
  return QString::fromUtf8(f.readAll());
}

// docs/presets.md's key tables: "## `section`..." then "| `key` | default | meaning |" rows.
std::map<std::string, std::pair<std::string, std::string>> parse_docs(const QString& md) {
  std::map<std::string, std::pair<std::string, std::string>> out;
  std::vector<std::string> sections;  // backticked names of the current "##" heading
  static const QRegularExpression tick("`([^`]+)`");
  for (const QString& line : md.split('\n')) {
    if (line.startsWith("## ")) {
      sections.clear();
      const QString head = line.section(':', 0, 0);
      for (auto it = tick.globalMatch(head); it.hasNext();) sections.push_back(it.next().captured(1).toStdString());
      continue;
    }
    if (!line.startsWith("| `")) continue;
    const QStringList cells = line.split('|');
    if (cells.size() < 5) continue;
    const std::string def = cells[2].trimmed().remove('`').toStdString();
    const std::string meaning = cells[3].trimmed().remove('`').toStdString();
    for (auto it = tick.globalMatch(cells[1]); it.hasNext();) {
      std::string key = it.next().captured(1).toStdString();
      if (key.find('*') != std::string::npos) continue;
      std::string path;
      const std::string first = key.substr(0, key.find('.'));
      if (sections.size() > 1 && std::find(sections.begin(), sections.end(), first) != sections.end())
        path = "/" + key;  // "dynamics.steps" under "## `dynamics`, `output`"
      else if (sections.size() == 1)
        path = "/" + sections[0] + "/" + key;
      else
        path = "/" + key;  // top level
      for (char& c : path)
        if (c == '.') c = '/';
      out[path] = {def, meaning};
    }
  }
  return out;
}

// Units of the quantities (README "Units and conventions": D = 1, k = 1).
QString unit_of(const std::string& path) {
  const auto ends = [&](const char* s) {
    const std::string t(s);
    return path.size() >= t.size() && path.compare(path.size() - t.size(), t.size(), t) == 0;
  };
  if (ends("pressure")) return "k";
  if (ends("kn") || ends("kt")) return "k";
  if (ends("_rate") || ends("servo_max_rate")) return "1/time";
  if (ends("/min") || ends("/max") || ends("skin")) return "D";
  if (ends("steps") || ends("interval") || ends("ramp_steps")) return "steps";
  if (ends("density")) return "mass/D²";
  if (ends("save_strains") || ends("strain_increment")) return "strain";
  if (ends("width") || ends("height")) return "px";
  return {};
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
  docs_ = parse_docs(read_resource(":/granbend/docs/presets.md"));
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
    if (doc != docs_.end() && !doc->second.second.empty()) tip << QString::fromStdString(doc->second.second);
    if (!s.value("description", "").empty()) tip << QString::fromStdString(s["description"].get<std::string>());
    QString range;
    if (s.contains("minimum") || s.contains("exclusiveMinimum") || s.contains("maximum")) {
      const QString lo = s.contains("minimum")            ? "[" + QString::fromStdString(s["minimum"].dump())
                         : s.contains("exclusiveMinimum") ? "(" + QString::fromStdString(s["exclusiveMinimum"].dump())
                                                          : "(-inf";
      const QString hi = s.contains("maximum") ? QString::fromStdString(s["maximum"].dump()) + "]" : "inf)";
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
