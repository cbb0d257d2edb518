#include "app/studio/export_dialog.hpp"

#include <QComboBox>
#include <QCoreApplication>
#include <QDialogButtonBox>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QProgressBar>
#include <QPushButton>
#include <QSpinBox>
#include <QVBoxLayout>
#include <QtConcurrent/QtConcurrentRun>
#include <cmath>

#include "core/export/options.hpp"
#include "core/session/session.hpp"
#include "core/util/error.hpp"

namespace md::studio {

namespace {
using exporting::OptionDecl;

// The file name an export of `format` gets by default, in the session's folder.
QString defaultName(const QString& format) {
  if (format == "exr" || format == "png16" || format == "tiff16")
    return "export/map." + (format == "exr" ? QString("exr") : format == "png16" ? QString("png") : QString("tif"));
  if (format == "report") return "export/report";
  if (format == "ptm") return "export/rti.ptm";
  if (format == "dzi") return "export/tiles.dzi";
  return "export/surface." + format;
}
}  // namespace

ExportDialog::ExportDialog(const QString& sessionDir, QWidget* parent) : QDialog(parent), dir_(sessionDir) {
  setWindowTitle(tr("Export"));
  setObjectName("exportDialog");
  auto* form = new QFormLayout;
  for (const auto& d : exporting::optionDecls()) {
    QWidget* w = nullptr;
    const QString def = QString::fromStdString(d.default_value);
    if (d.type == OptionDecl::Type::Choice) {
      auto* c = new QComboBox(this);
      for (const auto& ch : d.choices) c->addItem(QString::fromStdString(ch));
      c->setCurrentText(def);
      w = c;
    } else if (d.type == OptionDecl::Type::Integer) {
      auto* sb = new QSpinBox(this);
      sb->setRange(int(d.min), int(d.max));
      sb->setValue(def.toInt());
      w = sb;
    } else {
      auto* sb = new QDoubleSpinBox(this);
      sb->setDecimals(2);
      sb->setRange(d.min, d.max);
      sb->setValue(def.toDouble());
      w = sb;
    }
    w->setObjectName(QString::fromStdString("option_" + d.name));
    w->setToolTip(QString::fromStdString(d.help));
    auto* label = new QLabel(QCoreApplication::translate("md::exporting::OptionDecl", d.label.c_str()), this);
    form->addRow(label, w);
    fields_[d.name] = w;
    labels_[d.name] = label;
    if (d.name == "format") {
      format_ = static_cast<QComboBox*>(w);
      path_ = new QLineEdit(this);
      path_->setObjectName("exportPath");
      path_->setMinimumWidth(360);
      auto* browse = new QPushButton(tr("Browse…"), this);
      connect(browse, &QPushButton::clicked, this, &ExportDialog::browse);
      auto* row = new QHBoxLayout;
      row->addWidget(path_, 1);
      row->addWidget(browse);
      form->addRow(tr("Save to"), row);
    }
  }
  bar_ = new QProgressBar(this);
  bar_->setRange(0, 1000);
  bar_->setValue(0);
  status_ = new QLabel(this);
  status_->setObjectName("exportStatus");
  status_->setWordWrap(true);
  status_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  auto* buttons = new QDialogButtonBox(this);
  export_ = buttons->addButton(tr("Export"), QDialogButtonBox::AcceptRole);
  cancel_ = buttons->addButton(tr("Cancel export"), QDialogButtonBox::ActionRole);
  close_ = buttons->addButton(QDialogButtonBox::Close);
  cancel_->setEnabled(false);
  connect(export_, &QPushButton::clicked, this, &ExportDialog::startExport);
  connect(cancel_, &QPushButton::clicked, this, &ExportDialog::cancelExport);
  connect(close_, &QPushButton::clicked, this, &QDialog::reject);
  auto* top = new QVBoxLayout(this);
  top->addLayout(form);
  top->addWidget(bar_);
  top->addWidget(status_);
  top->addWidget(buttons);
  watcher_ = new QFutureWatcher<Outcome>(this);
  connect(watcher_, &QFutureWatcher<Outcome>::finished, this, &ExportDialog::onFinished);
  connect(format_, &QComboBox::currentTextChanged, this, [this](const QString& f) {
    const QString old = path_->text().trimmed();
    if (old.isEmpty() || old.startsWith(dir_ + "/export/")) {
      path_->setText(dir_ + "/" + defaultName(f));
    } else {  // a path of one's own keeps its name, with the new format's suffix
      std::filesystem::path p = old.toStdString();
      p.replace_extension(std::filesystem::path(defaultName(f).toStdString()).extension());
      path_->setText(QString::fromStdString(p.string()));
    }
    updateFields();
  });
  path_->setText(dir_ + "/" + defaultName(format_->currentText()));
  updateFields();
}

ExportDialog::~ExportDialog() {
  // Only reached while an export runs when the parent goes away: the worker is told to stop.
  if (cancelToken_) cancelToken_->cancel();
  if (watcher_ && watcher_->isRunning()) watcher_->waitForFinished();
}

void ExportDialog::updateFields() {
  const auto f = exporting::parseFormat(format_->currentText().toStdString());
  for (const auto& d : exporting::optionDecls()) {
    if (d.name == "format") continue;
    const bool on = exporting::optionApplies(d, f);
    fields_[d.name]->setEnabled(on);
    labels_[d.name]->setEnabled(on);
  }
}

void ExportDialog::browse() {
  const QString f = format_->currentText();
  QString p;
  if (f == "report") p = QFileDialog::getExistingDirectory(this, tr("Report folder"), path_->text());
  else p = QFileDialog::getSaveFileName(this, tr("Export to"), path_->text());
  if (!p.isEmpty()) path_->setText(p);
}

void ExportDialog::setFormat(const QString& format) { format_->setCurrentText(format); }
void ExportDialog::setPath(const QString& path) { path_->setText(path); }
QString ExportDialog::path() const { return path_->text(); }
QWidget* ExportDialog::field(const QString& name) const {
  const auto it = fields_.find(name.toStdString());
  return it == fields_.end() ? nullptr : it->second;
}

void ExportDialog::setOptionText(const QString& name, const QString& value) {
  QWidget* w = field(name);
  if (auto* c = qobject_cast<QComboBox*>(w)) c->setCurrentText(value);
  else if (auto* s = qobject_cast<QSpinBox*>(w)) s->setValue(value.toInt());
  else if (auto* d = qobject_cast<QDoubleSpinBox*>(w)) d->setValue(value.toDouble());
}

exporting::ExportOptions ExportDialog::options() const {
  exporting::ExportOptions o;
  for (const auto& [name, w] : fields_) {
    QString text;
    if (auto* c = qobject_cast<QComboBox*>(w)) text = c->currentText();
    else if (auto* s = qobject_cast<QSpinBox*>(w)) text = QString::number(s->value());
    else if (auto* d = qobject_cast<QDoubleSpinBox*>(w)) text = QString::number(d->value(), 'g', 10);
    exporting::setOption(o, name, text.toStdString());
  }
  return o;
}

bool ExportDialog::isRunning() const { return watcher_->isRunning(); }
QString ExportDialog::statusText() const { return status_->text(); }

void ExportDialog::startExport() {
  if (watcher_->isRunning()) return;
  exporting::ExportOptions o;
  try {
    o = options();
  } catch (const std::exception& e) {
    status_->setText(QString::fromUtf8(e.what()));
    emit failed(status_->text());
    return;
  }
  const QString out = path_->text().trimmed();
  if (out.isEmpty()) {
    status_->setText(tr("Choose where to save the export."));
    emit failed(status_->text());
    return;
  }
  // the default export/ folder is made for the person; a folder they typed must exist
  if (out.startsWith(dir_ + "/export/")) {
    std::error_code ec;
    std::filesystem::create_directories((dir_ + "/export").toStdString(), ec);
  }
  cancelToken_ = std::make_shared<CancelToken>();
  bar_->setValue(0);
  status_->setText(tr("Exporting…"));
  export_->setEnabled(false);
  cancel_->setEnabled(true);
  const std::string dir = dir_.toStdString(), outPath = out.toStdString();
  auto token = cancelToken_;
  // the dialog outlives the worker: Close is refused while it runs, and the destructor waits for it
  ProgressFn progress = [this](double f, const std::string& text) {
    const QString t = QString::fromStdString(text);
    QMetaObject::invokeMethod(this, [this, f, t] { onProgress(f, t); }, Qt::QueuedConnection);
  };
  watcher_->setFuture(QtConcurrent::run([dir, outPath, o, progress, token]() {
    Outcome r;
    try {
      const Session s = Session::open(dir, Session::Mode::ReadOnly);
      const auto rep = exporting::exportSession(s, outPath, o, progress, token.get());
      r.ok = true;
      for (const auto& f : rep.files) r.files << QString::fromStdString(f.string());
      QStringList notes;
      for (const auto& m : rep.messages) notes << QString::fromStdString(m);
      r.message = notes.join("\n");
    } catch (const Cancelled&) {
      r.cancelled = true;
    } catch (const std::exception& e) {
      r.message = QString::fromUtf8(e.what());
    }
    return r;
  }));
}

void ExportDialog::reject() {
  if (watcher_->isRunning()) {
    status_->setText(tr("An export is running: cancel it first."));
    return;
  }
  QDialog::reject();
}

void ExportDialog::cancelExport() {
  if (cancelToken_) cancelToken_->cancel();
}

void ExportDialog::onProgress(double fraction, const QString& text) {
  bar_->setValue(int(std::lround(std::clamp(fraction, 0.0, 1.0) * 1000)));
  status_->setText(text);
}

void ExportDialog::onFinished() {
  const Outcome r = watcher_->result();
  export_->setEnabled(true);
  cancel_->setEnabled(false);
  if (r.ok) {
    bar_->setValue(1000);
    QString text = tr("Wrote %1").arg(r.files.join(", "));
    if (!r.message.isEmpty()) text += "\n" + r.message;
    status_->setText(text);
    emit exported(r.files);
  } else if (r.cancelled) {
    status_->setText(tr("Export cancelled."));
    emit failed(status_->text());
  } else {
    status_->setText(r.message);
    emit failed(r.message);
  }
}

}  // namespace md::studio
