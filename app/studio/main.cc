// boresight-studio: the desktop application. Arguments are parsed before any QApplication
// exists, so --help and --version work without a display.

#include <QApplication>
#include <QCommandLineParser>
#include <QCoreApplication>
#include <QIcon>
#include <QStringList>
#include <cstdio>

#include "core/util/version.h"
#include "ui/main_window.h"

namespace {

struct Arguments {
  QString flight_path;  // manifest or session file, empty for the default
  bool demo = false;
};

// Returns -1 to go on, or the exit code when the program should end now.
int ParseArguments(int argc, char** argv, Arguments* arguments) {
  QStringList list;
  for (int i = 0; i < argc; ++i) list << QString::fromLocal8Bit(argv[i]);
  QCommandLineParser parser;
  parser.setApplicationDescription(
      QStringLiteral("boresight-studio: calibrate the boresight angles and lever arm between a "
                     "LiDAR and an INS from an ordinary survey flight, without targets."));
  const QCommandLineOption help({"h", "help"}, QStringLiteral("Show this help and exit."));
  const QCommandLineOption version({"v", "version"}, QStringLiteral("Show the version and exit."));
  const QCommandLineOption demo(
      "demo", QStringLiteral("Open the built-in simulated demo flight (created on first use)."));
  parser.addOption(help);
  parser.addOption(version);
  parser.addOption(demo);
  parser.addPositionalArgument(
      "FILE",
      QStringLiteral("A flight manifest (.yaml) or a saved session (.bsession.json) to "
                     "open. Without it the most recent flight, or the demo, opens."),
      "[FILE]");
  if (!parser.parse(list)) {
    std::fprintf(stderr, "boresight-studio: %s\nTry 'boresight-studio --help'.\n",
                 qPrintable(parser.errorText()));
    return 2;
  }
  if (parser.isSet(help)) {
    std::printf("Usage: boresight-studio [options] [FILE]\n%s",
                qPrintable(parser.helpText().section('\n', 1)));
    return 0;
  }
  if (parser.isSet(version)) {
    std::printf("boresight-studio %s\n", boresight::VersionString());
    return 0;
  }
  const QStringList positional = parser.positionalArguments();
  if (positional.size() > 1) {
    std::fprintf(stderr, "boresight-studio: expected at most one FILE, got %lld\n",
                 static_cast<long long>(positional.size()));
    return 2;
  }
  if (!positional.isEmpty()) arguments->flight_path = positional.front();
  arguments->demo = parser.isSet(demo);
  return -1;
}

}  // namespace

int main(int argc, char** argv) {
  Arguments arguments;
  const int early_exit = ParseArguments(argc, argv, &arguments);
  if (early_exit >= 0) return early_exit;

  QApplication app(argc, argv);
  QCoreApplication::setOrganizationName(QStringLiteral("boresight"));
  QCoreApplication::setApplicationName(QStringLiteral("boresight-studio"));
  QCoreApplication::setApplicationVersion(QString::fromLatin1(boresight::VersionString()));
  // The installed theme icon (hicolor "boresight"), else the copy built in.
  QApplication::setWindowIcon(QIcon::fromTheme(QStringLiteral("boresight"),
                                               QIcon(QStringLiteral(":/icons/boresight.png"))));
  QGuiApplication::setDesktopFileName(QStringLiteral("boresight-studio"));
  boresight::ui::MainWindow window;
  window.show();
  window.OpenInitial(arguments.flight_path, arguments.demo);
  return app.exec();
}
