#pragma once
// Marks texts of core/ that the studio shows (option labels, help lines) for Qt's lupdate, which
// collects every QT_TRANSLATE_NOOP(context, text) of the files app/studio/CMakeLists.txt lists.
// In core the macro is the text itself (core has no Qt); the studio translates the text at run time
// with QCoreApplication::translate(context, text). Include this in .cpp files only.
#ifndef QT_TRANSLATE_NOOP
#define QT_TRANSLATE_NOOP(scope, x) x
#endif
