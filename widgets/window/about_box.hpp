#pragma once
// Help > About: the application, its version (core/common/version.hpp, set at build time), the Qt and
// Qwt versions it was built with and runs on, and the licences and citations of the data it ships
// (resources/profiles/README.md).
#include <QString>

class QWidget;

namespace rrf::gui {

// The box's text (rich text), also for tests.
QString aboutText();
void showAboutBox(QWidget* parent);

}  // namespace rrf::gui
