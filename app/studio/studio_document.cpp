#include "app/studio/studio_document.hpp"

#include <QFileInfo>
#include <unistd.h>

#include "core/rig/dome_layout.hpp"
#include "core/util/error.hpp"
#include "core/util/log.hpp"

namespace md::studio {

namespace {
QString describe(const std::exception& e) {
  if (const auto* me = dynamic_cast<const md::Error*>(&e))
    return QString::fromStdString(md::formatError(me->where(), me->field(), me->reason()));
  return QString::fromLocal8Bit(e.what());
}

std::optional<std::string> fieldOf(const md::Json& sample, const std::string& key) {
  if (sample.is_object() && sample.contains(key) && sample[key].is_string()) return sample[key].get<std::string>();
  return std::nullopt;
}
}  // namespace

StudioDocument::StudioDocument(QObject* parent) : QObject(parent), undo_(new QUndoStack(this)) {}

StudioDocument::~StudioDocument() = default;

bool StudioDocument::adopt(const std::function<md::Session()>& make, bool keepHistory, const std::string& logText,
                           QString* error) {
  try {
    session_ = std::make_shared<md::Session>(make());
    if (!keepHistory) undo_->clear();
    if (!logText.empty()) md::log::info("studio", logText);
    emit sessionChanged();
    return true;
  } catch (const std::exception& e) {
    const QString msg = describe(e);
    md::log::error("studio", msg.toStdString());
    if (error) *error = msg;
    return false;
  }
}

bool StudioDocument::open(const QString& dir, QString* error, bool readOnly) {
  const std::filesystem::path p = dir.toStdString();
  // Writable when the folder is; a read-only folder (a finished capture on a share, a DVD) is
  // still browsable.
  const bool writable = !readOnly && ::access(p.c_str(), W_OK) == 0;
  return adopt([&] { return md::Session::open(p, writable ? md::Session::Mode::ReadWrite : md::Session::Mode::ReadOnly); },
               false, "opened session " + p.string() + (writable ? "" : " (read-only)"), error);
}

bool StudioDocument::create(const QString& dir, const QString& sampleName, QString* error) {
  return adopt(
      [&] {
        md::Rig rig;
        rig.name = "default dome";
        rig.lights = md::defaultDomeLayout();
        md::Json sample = md::Json::object();
        if (!sampleName.isEmpty()) sample["name"] = sampleName.toStdString();
        return md::Session::create(dir.toStdString(), rig, md::CapturePlan{}, sample);
      },
      false, "created session " + dir.toStdString(), error);
}

bool StudioDocument::reload(QString* error) {
  if (!session_) return false;
  const std::filesystem::path dir = session_->dir();
  const md::Session::Mode mode = session_->mode();
  return adopt([&] { return md::Session::open(dir, mode); }, true, {}, error);
}

void StudioDocument::close() {
  if (!session_) return;
  session_.reset();
  undo_->clear();
  emit sessionChanged();
}

bool StudioDocument::isWritable() const { return session_ && session_->mode() == md::Session::Mode::ReadWrite; }

QString StudioDocument::dir() const { return session_ ? QString::fromStdString(session_->dir().string()) : QString(); }

QString StudioDocument::sampleField(const std::string& key) const {
  if (!session_) return {};
  return QString::fromStdString(fieldOf(session_->sample(), key).value_or(std::string()));
}

void StudioDocument::applySampleField(const std::string& key, const std::optional<std::string>& value) {
  if (!session_) throw md::InputError("studio", key, "no session is open");
  md::Json sample = session_->sample().is_object() ? session_->sample() : md::Json::object();
  if (value)
    sample[key] = *value;
  else
    sample.erase(key);
  session_->setSample(sample);  // validates and saves atomically; throws on failure
  emit sampleChanged();
}

bool StudioDocument::setSampleField(const std::string& key, const QString& value, QString* error) {
  if (!session_) {
    if (error) *error = tr("No session is open.");
    return false;
  }
  if (!isWritable()) {
    const QString msg = tr("The session %1 is read-only; it cannot be edited.").arg(dir());
    if (error) *error = msg;
    emit editFailed(msg);
    return false;
  }
  const std::optional<std::string> oldValue = fieldOf(session_->sample(), key);
  const std::optional<std::string> newValue =
      value.isEmpty() ? std::nullopt : std::optional<std::string>(value.toStdString());
  if (oldValue == newValue) return false;
  try {
    applySampleField(key, newValue);
  } catch (const std::exception& e) {
    const QString msg = describe(e);
    md::log::error("studio", msg.toStdString());
    if (error) *error = msg;
    emit editFailed(msg);
    return false;
  }
  QString text;
  if (key == "name")
    text = tr("Rename sample to \"%1\"").arg(value);
  else if (key == "description")
    text = tr("Edit sample description");
  else
    text = tr("Set sample %1").arg(QString::fromStdString(key));
  undo_->push(new SetSampleFieldCommand(this, key, oldValue, newValue, text, true));
  return true;
}

// ---------------- SetSampleFieldCommand ----------------

SetSampleFieldCommand::SetSampleFieldCommand(StudioDocument* doc, std::string key, std::optional<std::string> oldValue,
                                             std::optional<std::string> newValue, const QString& text,
                                             bool alreadyApplied)
    : QUndoCommand(text),
      doc_(doc),
      key_(std::move(key)),
      old_(std::move(oldValue)),
      new_(std::move(newValue)),
      skipRedo_(alreadyApplied) {}

void SetSampleFieldCommand::redo() {
  if (skipRedo_) {
    skipRedo_ = false;
    return;
  }
  apply(new_);
}

void SetSampleFieldCommand::undo() { apply(old_); }

void SetSampleFieldCommand::apply(const std::optional<std::string>& v) {
  // QUndoCommand cannot fail; a save that fails (disk full, folder became read-only) is reported
  // and leaves the session file as it was.
  try {
    doc_->applySampleField(key_, v);
  } catch (const std::exception& e) {
    const QString msg = describe(e);
    md::log::error("studio", msg.toStdString());
    emit doc_->editFailed(msg);
  }
}

}  // namespace md::studio
