// Operator panel for rviz on the ground station (issue 5, section 2): what the surface
// controller is doing, whether the links are healthy, the mission buttons, and the surface the
// cylinder_detector proposes with its Accept / Reject (issue 9).
//
// Threading: rviz processes the global callback queue in its UI thread, so the status callback
// may touch the widgets. Service calls and parameter reads go over the network (Wi-Fi in the
// field) and can take seconds: they run on worker threads and hand their result back to the UI
// thread through Qt's event queue, so the rviz window never freezes.
#pragma once

#include "surface_teleop/ros/teleop_command_link.h"

#include <ros/ros.h>
#include <rviz/panel.h>
#include <surface_teleop/ControllerStatus.h>
#include <surface_teleop/SurfaceCandidate.h>

#include <QString>

#include <array>
#include <memory>
#include <string>

class QDoubleSpinBox;
class QGroupBox;
class QLabel;
class QPushButton;
class QTimer;

namespace surface_teleop
{
namespace rviz_plugins
{
class OperatorPanel : public rviz::Panel
{
  Q_OBJECT
public:
  explicit OperatorPanel(QWidget* parent = nullptr);
  ~OperatorPanel() override;

  void onInitialize() override;
  void load(const rviz::Config& config) override;
  void save(rviz::Config config) const override;

private Q_SLOTS:
  void showStatusAge();

private:
  // The controller's mission actions (authenticated when auth/enabled), in the order of the
  // buttons.
  enum Mission
  {
    kTakeoff = 0,
    kEngage,
    kHold,
    kLand,
    kMissionCount
  };

  void subscribe();
  void onStatus(const ControllerStatus::ConstPtr& msg);
  void makeActionClient();
  void callMission(Mission mission);
  void showAnswer(Mission mission, const QString& text, bool success);
  void onCandidate(const SurfaceCandidate::ConstPtr& msg);
  // The detector's ~accept (with the candidate shown and the stand-off set) or ~reject.
  void decideCandidate(bool accept);
  void showCandidateAnswer(const QString& text, bool success);
  void fetchSurfaceParameters();
  void showSurfaceParameters(const QString& text);

  // Runs `work` on a worker thread and `done` in the UI thread afterwards, unless the panel has
  // been destroyed meanwhile (the liveness token is only read and reset in the UI thread).
  template <typename Result, typename Work, typename Done>
  void runInBackground(Work work, Done done);

  std::string controller_ns_ = "/surface_controller";
  std::string detector_ns_ = "/cylinder_detector";
  double service_timeout_s_ = 5.0;
  double status_timeout_s_ = 1.0;

  ros::NodeHandle nh_;
  std::shared_ptr<ros_glue::MissionActionClient> actions_;  // null: auth/* parameters unusable
  ros::Subscriber status_sub_;
  ros::Subscriber candidate_sub_;
  SurfaceCandidate::ConstPtr last_candidate_;
  bool standoff_set_by_operator_ = false;
  ControllerStatus::ConstPtr last_status_;
  ros::WallTime last_status_time_;
  std::uint8_t shown_surface_type_ = 255;  // none fetched yet
  std::shared_ptr<OperatorPanel*> alive_;

  QLabel* state_label_ = nullptr;
  QLabel* on_surface_label_ = nullptr;
  QLabel* surface_label_ = nullptr;
  QLabel* surface_parameters_label_ = nullptr;
  QLabel* distance_label_ = nullptr;
  QLabel* status_age_label_ = nullptr;
  QLabel* teleop_link_label_ = nullptr;
  QLabel* odometry_label_ = nullptr;
  QLabel* localization_label_ = nullptr;
  QLabel* rejected_label_ = nullptr;
  QLabel* disturbance_label_ = nullptr;
  QLabel* failsafe_label_ = nullptr;
  QLabel* battery_label_ = nullptr;
  QLabel* answer_label_ = nullptr;
  std::array<QPushButton*, kMissionCount> mission_buttons_{};
  QGroupBox* detected_cylinder_group_ = nullptr;
  QLabel* candidate_status_label_ = nullptr;
  QLabel* candidate_structure_label_ = nullptr;
  QLabel* candidate_fit_label_ = nullptr;
  QLabel* candidate_surface_label_ = nullptr;
  QLabel* candidate_answer_label_ = nullptr;
  QDoubleSpinBox* standoff_box_ = nullptr;
  QPushButton* accept_button_ = nullptr;
  QPushButton* reject_button_ = nullptr;
  QTimer* age_timer_ = nullptr;
};

}  // namespace rviz_plugins
}  // namespace surface_teleop
