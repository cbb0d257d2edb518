#pragma once
// StudioDocument: the session the studio has open, and the undo stack of the edits made to it.
// Every user edit goes through a QUndoCommand on undoStack() (see ARCHITECTURE-NOTES: undo from the
// start). The session is opened writable when the folder allows it, read-only otherwise (edits are
// then refused with a clear message).
#include <QObject>
#include <QUndoCommand>
#include <QUndoStack>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "core/session/session.hpp"

namespace md::studio {

class StudioDocument : public QObject {
  Q_OBJECT
public:
  explicit StudioDocument(QObject* parent = nullptr);
  ~StudioDocument() override;

  // Opens `dir` (writable if the folder is and `readOnly` is false). On failure returns false and
  // sets `error` (file, field, reason); the previously open session stays open.
  bool open(const QString& dir, QString* error = nullptr, bool readOnly = false);
  // Creates a new session in `dir` with the default dome, an empty capture plan and the sample name.
  bool create(const QString& dir, const QString& sampleName, QString* error = nullptr);
  void close();
  // Reads the open session again from disk (after a processing step wrote into it), in the same
  // mode; the undo history stays. On failure returns false, sets `error` and keeps the old state.
  bool reload(QString* error = nullptr);

  bool isOpen() const { return session_ != nullptr; }
  bool isWritable() const;
  std::shared_ptr<md::Session> session() const { return session_; }
  QString dir() const;
  QUndoStack* undoStack() const { return undo_; }

  // A string field of the session's sample object ("" when absent).
  QString sampleField(const std::string& key) const;
  QString sampleName() const { return sampleField("name"); }

  // The undoable edit: sets sample[key] = value (an empty value removes the key). Saves at once;
  // if saving fails nothing is pushed and `error` says why. Returns true if something changed.
  bool setSampleField(const std::string& key, const QString& value, QString* error = nullptr);

  // Applies a value directly, without the undo stack (used by the commands). Throws md::Error.
  void applySampleField(const std::string& key, const std::optional<std::string>& value);

signals:
  void sessionChanged();  // opened, created or closed
  void sampleChanged();   // the sample object was edited (or an edit undone)
  void editFailed(const QString& message);

private:
  // Replaces the open session with the one `make` returns (the undo history starts anew unless
  // `keepHistory`) and logs `logText`; on failure the previous session stays and `error` says why.
  bool adopt(const std::function<md::Session()>& make, bool keepHistory, const std::string& logText, QString* error);

  std::shared_ptr<md::Session> session_;
  QUndoStack* undo_;
};

// Sets one field of the session's sample ("name", "description", ...). The first redo() is skipped
// when the document already applied the value (StudioDocument::setSampleField does that, so a
// failing save never reaches the stack).
class SetSampleFieldCommand : public QUndoCommand {
public:
  SetSampleFieldCommand(StudioDocument* doc, std::string key, std::optional<std::string> oldValue,
                        std::optional<std::string> newValue, const QString& text, bool alreadyApplied);
  void undo() override;
  void redo() override;

private:
  void apply(const std::optional<std::string>& v);
  StudioDocument* doc_;
  std::string key_;
  std::optional<std::string> old_, new_;
  bool skipRedo_;
};

}  // namespace md::studio
