// The session worker's cancellation by job number: a request cancelled while it still waits in
// the worker's queue is answered `cancelled` without running, and a later job's request is not
// affected by an earlier job's cancellation.
#include "ui/worker/session_worker.h"

#include <gtest/gtest.h>

#include <QObject>
#include <QSemaphore>
#include <QString>
#include <QThread>
#include <map>
#include <string>

#include "tests/ui/gui_test_support.h"

namespace boresight::ui {
namespace {

using testing::EnsureApplication;
using testing::WaitUntil;

class SessionWorkerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    EnsureApplication();
    worker_ = new SessionWorker();
    worker_->moveToThread(&thread_);
    QObject::connect(&thread_, &QThread::finished, worker_, &QObject::deleteLater);
    thread_.start();
    QObject::connect(worker_, &SessionWorker::cancelled, &guard_,
                     [this](int job, const QString&) { answers_[job] = "cancelled"; });
    QObject::connect(worker_, &SessionWorker::failed, &guard_,
                     [this](int job, const QString&, const QString&) { answers_[job] = "failed"; });
  }
  void TearDown() override {
    gate_.release(100);  // never leave the worker blocked
    thread_.quit();
    thread_.wait();
  }
  // Holds the worker's thread until gate_ is released: the requests queued meanwhile wait.
  void BlockWorker() {
    QMetaObject::invokeMethod(
        worker_, [this] { gate_.acquire(); }, Qt::QueuedConnection);
  }
  // A load of a manifest that does not exist: it fails once it runs.
  void QueueLoad(int job) {
    LoadRequest request;
    request.job = job;
    request.manifest_path = QStringLiteral("/nonexistent/boresight-test/flight.yaml");
    QMetaObject::invokeMethod(
        worker_, [this, request] { worker_->Load(request); }, Qt::QueuedConnection);
  }

  QThread thread_;
  SessionWorker* worker_ = nullptr;
  QSemaphore gate_;
  QObject guard_;
  std::map<int, std::string> answers_;  // "cancelled" or "failed", by job
};

TEST_F(SessionWorkerTest, AJobCancelledWhileQueuedIsAnsweredCancelledWithoutRunning) {
  BlockWorker();
  QueueLoad(1);
  QueueLoad(2);
  worker_->Cancel(1);  // before job 1 has started
  gate_.release();
  ASSERT_TRUE(WaitUntil([&] { return answers_.size() == 2; }, 10000));
  EXPECT_EQ(answers_.at(1), "cancelled");  // run, it would have failed on the missing file
  EXPECT_EQ(answers_.at(2), "failed");     // job 2 ran: job 1's cancellation is not its own
}

TEST_F(SessionWorkerTest, CancellingAJobCancelsTheEarlierOnesStillQueued) {
  BlockWorker();
  QueueLoad(3);
  QueueLoad(4);
  QueueLoad(5);
  worker_->Cancel(4);
  worker_->Cancel(2);  // an older number does not lower the mark
  gate_.release();
  ASSERT_TRUE(WaitUntil([&] { return answers_.size() == 3; }, 10000));
  EXPECT_EQ(answers_.at(3), "cancelled");
  EXPECT_EQ(answers_.at(4), "cancelled");
  EXPECT_EQ(answers_.at(5), "failed");
}

}  // namespace
}  // namespace boresight::ui
