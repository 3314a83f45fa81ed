#include "surface_teleop/rviz/operator_panel.h"

#include <std_srvs/Trigger.h>
#include <surface_teleop/AcceptCandidate.h>
#include <surface_teleop/EstimatorStatus.h>
#include <xmlrpcpp/XmlRpcValue.h>
#include <pluginlib/class_list_macros.hpp>

#include <QCoreApplication>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QGridLayout>
#include <QGroupBox>
#include <QLabel>
#include <QPushButton>
#include <QTimer>
#include <QVBoxLayout>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <thread>

namespace surface_teleop
{
namespace rviz_plugins
{
namespace
{
const char* const kMissionNames[] = {"takeoff", "engage", "hold", "land"};
const std::uint8_t kMissionActions[] = {
    AuthenticatedAction::Request::TAKEOFF, AuthenticatedAction::Request::ENGAGE,
    AuthenticatedAction::Request::HOLD, AuthenticatedAction::Request::LAND};
// Alt+T, Alt+E, Alt+O, Alt+L (Alt+H and Alt+F are rviz's Help and File menus).
const char* const kMissionLabels[] = {"&Take off", "&Engage", "H&old", "&Land"};

QString coloured(const QString& text, const char* colour)
{
  return QString("<b><font color=\"%1\">%2</font></b>").arg(colour, text.toHtmlEscaped());
}

QString surfaceName(std::uint8_t type)
{
  switch (type)
  {
    case ControllerStatus::SURFACE_CYLINDER:
      return "cylinder";
    case ControllerStatus::SURFACE_PLANE:
      return "plane";
    case ControllerStatus::SURFACE_TUNNEL:
      return "tunnel";
    default:
      return "none";
  }
}

void formatValue(const XmlRpc::XmlRpcValue& value, std::ostream& out)
{
  switch (value.getType())
  {
    case XmlRpc::XmlRpcValue::TypeDouble:
      out << static_cast<double>(const_cast<XmlRpc::XmlRpcValue&>(value));
      break;
    case XmlRpc::XmlRpcValue::TypeInt:
      out << static_cast<int>(const_cast<XmlRpc::XmlRpcValue&>(value));
      break;
    case XmlRpc::XmlRpcValue::TypeArray:
      out << "(";
      for (int i = 0; i < value.size(); ++i)
      {
        out << (i ? ", " : "");
        formatValue(value[i], out);
      }
      out << ")";
      break;
    case XmlRpc::XmlRpcValue::TypeString:
      out << static_cast<std::string>(const_cast<XmlRpc::XmlRpcValue&>(value));
      break;
    default:
      out << "?";
  }
}
}  // namespace

OperatorPanel::OperatorPanel(QWidget* parent)
  : rviz::Panel(parent), alive_(std::make_shared<OperatorPanel*>(this))
{
  auto* layout = new QVBoxLayout(this);

  auto* mission_group = new QGroupBox("Mission");
  auto* mission_form = new QFormLayout(mission_group);
  state_label_ = new QLabel(coloured("no status", "red"));
  on_surface_label_ = new QLabel("-");
  surface_label_ = new QLabel("-");
  surface_parameters_label_ = new QLabel("-");
  surface_parameters_label_->setWordWrap(true);
  distance_label_ = new QLabel("-");
  mission_form->addRow("State:", state_label_);
  mission_form->addRow("On the surface:", on_surface_label_);
  mission_form->addRow("Surface:", surface_label_);
  mission_form->addRow("Parameters:", surface_parameters_label_);
  mission_form->addRow("Distance:", distance_label_);
  layout->addWidget(mission_group);

  auto* link_group = new QGroupBox("Link health");
  auto* link_form = new QFormLayout(link_group);
  status_age_label_ = new QLabel("-");
  teleop_link_label_ = new QLabel("-");
  odometry_label_ = new QLabel("-");
  localization_label_ = new QLabel("-");
  localization_label_->setWordWrap(true);
  rejected_label_ = new QLabel("-");
  rejected_label_->setWordWrap(true);
  disturbance_label_ = new QLabel("-");
  failsafe_label_ = new QLabel("-");
  failsafe_label_->setWordWrap(true);
  battery_label_ = new QLabel("-");
  link_form->addRow("Failsafe:", failsafe_label_);
  link_form->addRow("Battery:", battery_label_);
  link_form->addRow("Controller status:", status_age_label_);
  link_form->addRow("Operator link:", teleop_link_label_);
  link_form->addRow("Odometry:", odometry_label_);
  link_form->addRow("Localization:", localization_label_);
  link_form->addRow("Rejected commands:", rejected_label_);
  link_form->addRow("Disturbance:", disturbance_label_);
  layout->addWidget(link_group);

  auto* buttons = new QGridLayout;
  for (int i = 0; i < kMissionCount; ++i)
  {
    const auto mission = static_cast<Mission>(i);
    mission_buttons_[i] = new QPushButton(kMissionLabels[i]);
    mission_buttons_[i]->setObjectName(QString("mission_") + kMissionNames[i]);
    connect(mission_buttons_[i], &QPushButton::clicked, this,
            [this, mission] { callMission(mission); });
    buttons->addWidget(mission_buttons_[i], i / 2, i % 2);
  }
  layout->addLayout(buttons);
  answer_label_ = new QLabel("");
  answer_label_->setWordWrap(true);
  layout->addWidget(answer_label_);

  // The cylinder_detector's proposal (issue 9): the operator validates or rejects it before it
  // becomes the virtual surface; nothing changes the surface without Accept.
  detected_cylinder_group_ = new QGroupBox("Detected cylinder");
  detected_cylinder_group_->setObjectName("detected_cylinder");
  auto* detected_form = new QFormLayout(detected_cylinder_group_);
  candidate_status_label_ = new QLabel(coloured("no candidate", "black"));
  candidate_status_label_->setWordWrap(true);
  candidate_structure_label_ = new QLabel("-");
  candidate_structure_label_->setWordWrap(true);
  candidate_fit_label_ = new QLabel("-");
  candidate_surface_label_ = new QLabel("-");
  candidate_surface_label_->setWordWrap(true);
  standoff_box_ = new QDoubleSpinBox;
  standoff_box_->setObjectName("candidate_standoff");
  standoff_box_->setRange(0.5, 20.0);
  standoff_box_->setSingleStep(0.1);
  standoff_box_->setDecimals(2);
  standoff_box_->setSuffix(" m");
  connect(standoff_box_, QOverload<double>::of(&QDoubleSpinBox::valueChanged), this,
          [this](double)
          {
            standoff_set_by_operator_ = true;
            if (last_candidate_)
              onCandidate(last_candidate_);
          });
  detected_form->addRow("Detector:", candidate_status_label_);
  detected_form->addRow("Structure:", candidate_structure_label_);
  detected_form->addRow("Fit:", candidate_fit_label_);
  detected_form->addRow("Stand-off:", standoff_box_);
  detected_form->addRow("Surface:", candidate_surface_label_);
  auto* decision = new QGridLayout;
  accept_button_ = new QPushButton("&Accept");
  accept_button_->setObjectName("candidate_accept");
  reject_button_ = new QPushButton("&Reject");
  reject_button_->setObjectName("candidate_reject");
  connect(accept_button_, &QPushButton::clicked, this, [this] { decideCandidate(true); });
  connect(reject_button_, &QPushButton::clicked, this, [this] { decideCandidate(false); });
  accept_button_->setEnabled(false);
  reject_button_->setEnabled(false);
  decision->addWidget(accept_button_, 0, 0);
  decision->addWidget(reject_button_, 0, 1);
  detected_form->addRow(decision);
  candidate_answer_label_ = new QLabel("");
  candidate_answer_label_->setWordWrap(true);
  detected_form->addRow(candidate_answer_label_);
  layout->addWidget(detected_cylinder_group_);
  layout->addStretch(1);

  age_timer_ = new QTimer(this);
  connect(age_timer_, &QTimer::timeout, this, &OperatorPanel::showStatusAge);
}

OperatorPanel::~OperatorPanel()
{
  // Answers still in flight find the token gone and are dropped.
  alive_.reset();
}

void OperatorPanel::onInitialize()
{
  subscribe();
  age_timer_->start(200);
}

void OperatorPanel::load(const rviz::Config& config)
{
  rviz::Panel::load(config);
  QString ns;
  if (config.mapGetString("Controller", &ns) && !ns.isEmpty())
    controller_ns_ = ns.toStdString();
  if (config.mapGetString("Detector", &ns) && !ns.isEmpty())
    detector_ns_ = ns.toStdString();
  float timeout = 0.0f;
  if (config.mapGetFloat("Service Timeout", &timeout) && timeout > 0.0f)
    service_timeout_s_ = timeout;
  if (vis_manager_)
    subscribe();
}

void OperatorPanel::save(rviz::Config config) const
{
  rviz::Panel::save(config);
  config.mapSetValue("Controller", QString::fromStdString(controller_ns_));
  config.mapSetValue("Detector", QString::fromStdString(detector_ns_));
  config.mapSetValue("Service Timeout", service_timeout_s_);
}

void OperatorPanel::subscribe()
{
  // onInitialize() subscribes with the default namespace, load() with the configured one.
  const std::string topic = nh_.resolveName(controller_ns_ + "/status");
  if (status_sub_ && status_sub_.getTopic() == topic)
    return;
  status_sub_ = nh_.subscribe(topic, 5, &OperatorPanel::onStatus, this);
  makeActionClient();
  last_status_.reset();
  candidate_sub_ = nh_.subscribe(nh_.resolveName(detector_ns_ + "/candidate"), 2,
                                 &OperatorPanel::onCandidate, this);
  last_candidate_.reset();
  shown_surface_type_ = 255;
  ROS_INFO("surface_teleop/OperatorPanel: watching %s", topic.c_str());
}

void OperatorPanel::onStatus(const ControllerStatus::ConstPtr& msg)
{
  if (!last_status_)
    ROS_INFO("surface_teleop/OperatorPanel: receiving %s", status_sub_.getTopic().c_str());
  last_status_ = msg;
  last_status_time_ = ros::WallTime::now();
  const bool flying = msg->state == ControllerStatus::STATE_TELEOP;
  state_label_->setText(
      coloured(QString::fromStdString(msg->state_name), flying ? "green" : "black"));
  on_surface_label_->setText(msg->on_surface ? "yes" : "no");
  surface_label_->setText(surfaceName(msg->surface_type));
  if (msg->surface_type != shown_surface_type_)
  {
    shown_surface_type_ = msg->surface_type;
    fetchSurfaceParameters();
  }

  // The paper's indicators: under 5 cm is the target, under 10 cm acceptable (Section IV).
  const double d_cm = 100.0 * msg->distance_to_surface;
  const char* colour = !std::isfinite(d_cm) ? "black"
                       : d_cm < 5.0         ? "green"
                       : d_cm < 10.0        ? "orange"
                                            : "red";
  distance_label_->setText(
      std::isfinite(d_cm) ? coloured(QString("%1 cm").arg(d_cm, 0, 'f', 1), colour) : "-");

  teleop_link_label_->setText(msg->teleop_link_ok ? coloured("OK", "green")
                                                  : coloured("LOST", "red"));
  odometry_label_->setText(msg->odometry_ok ? coloured("OK", "green") : coloured("LOST", "red"));
  // The estimator's health: DEGRADED has suspended tele-operation, LOST is landing the MAV.
  const QString reason = QString::fromStdString(msg->localization_reason);
  switch (msg->localization_health)
  {
    case EstimatorStatus::HEALTH_OK:
      localization_label_->setText(coloured("OK", "green"));
      break;
    case EstimatorStatus::HEALTH_DEGRADED:
      localization_label_->setText(coloured("DEGRADED: holding", "orange") +
                                   (reason.isEmpty() ? "" : " (" + reason.toHtmlEscaped() + ")"));
      break;
    default:
      localization_label_->setText(coloured("LOST: landing", "red") +
                                   (reason.isEmpty() ? "" : " (" + reason.toHtmlEscaped() + ")"));
  }
  // The failsafe in force and why: the operator sees a landing coming (and its countdown).
  static const char* const kFailsafeColours[] = {"green", "orange", "orange", "red"};
  const QString failsafe_reason = QString::fromStdString(msg->failsafe_reason).toHtmlEscaped();
  failsafe_label_->setText(coloured(QString::fromStdString(msg->failsafe_name),
                                    kFailsafeColours[std::min<int>(msg->failsafe, 3)]) +
                           (failsafe_reason.isEmpty() ? "" : ": " + failsafe_reason));
  battery_label_->setText(std::isfinite(msg->battery_percent)
                              ? coloured(QString("%1 %").arg(msg->battery_percent, 0, 'f', 0),
                                         msg->failsafe_battery_critical ? "red"
                                         : msg->failsafe_battery_low    ? "orange"
                                                                        : "green")
                              : QString("no /dji_sdk/battery_state"));
  rejected_label_->setText(
      QString("%1 (forged %2, replayed %3, unknown key %4, stale %5, future %6)%7")
          .arg(msg->commands_rejected)
          .arg(msg->commands_refused_bad_tag)
          .arg(msg->commands_refused_replay)
          .arg(msg->commands_refused_unknown_key)
          .arg(msg->commands_refused_stale)
          .arg(msg->commands_refused_future)
          .arg(msg->link_authenticated ? "" : ", NOT AUTHENTICATED"));
  const auto& w = msg->disturbance;
  disturbance_label_->setText(QString("(%1, %2, %3) m/s², |w| %4")
                                  .arg(w.x, 0, 'f', 2)
                                  .arg(w.y, 0, 'f', 2)
                                  .arg(w.z, 0, 'f', 2)
                                  .arg(std::sqrt(w.x * w.x + w.y * w.y + w.z * w.z), 0, 'f', 2));
  showStatusAge();
}

void OperatorPanel::showStatusAge()
{
  // Wall time on purpose: a stalled link also stalls /clock on the ground station.
  if (!last_status_)
  {
    status_age_label_->setText(
        coloured(QString::fromStdString("none on " + status_sub_.getTopic()), "red"));
    return;
  }
  const double age_s = (ros::WallTime::now() - last_status_time_).toSec();
  if (age_s > status_timeout_s_)
  {
    status_age_label_->setText(coloured(QString("silent for %1 s").arg(age_s, 0, 'f', 1), "red"));
    state_label_->setText(
        coloured(QString::fromStdString(last_status_->state_name) + " (stale)", "red"));
  }
  else
  {
    status_age_label_->setText(coloured("receiving", "green"));
  }
}

template <typename Result, typename Work, typename Done>
void OperatorPanel::runInBackground(Work work, Done done)
{
  std::weak_ptr<OperatorPanel*> alive = alive_;
  std::thread(
      [alive, work, done]()
      {
        Result result = work();
        QMetaObject::invokeMethod(
            QCoreApplication::instance(),
            [alive, done, result]()
            {
              if (auto panel = alive.lock())
                done(**panel, result);
            },
            Qt::QueuedConnection);
      })
      .detach();
}

void OperatorPanel::makeActionClient()
{
  // The rviz node's private auth/* parameters (launch/ground_station.launch: key 2).
  try
  {
    actions_ =
        std::make_shared<ros_glue::MissionActionClient>(ros::NodeHandle("~"), controller_ns_);
    for (QPushButton* button : mission_buttons_)
      button->setEnabled(true);
  }
  catch (const ros_glue::ParameterError& error)
  {
    actions_.reset();
    ROS_ERROR("surface_teleop/OperatorPanel: mission buttons disabled: %s", error.what());
    answer_label_->setText(coloured(QString("mission buttons disabled: ") + error.what(), "red"));
    for (QPushButton* button : mission_buttons_)
      button->setEnabled(false);
  }
}

void OperatorPanel::callMission(Mission mission)
{
  const std::string service = controller_ns_ + "/" + kMissionNames[mission];
  const double timeout_s = service_timeout_s_;
  mission_buttons_[mission]->setEnabled(false);
  answer_label_->setText(QString::fromStdString(service + ": calling..."));
  struct Answer
  {
    bool success = false;
    std::string text;
  };
  // The worker holds its own reference: the panel may be destroyed while it waits.
  const std::shared_ptr<ros_glue::MissionActionClient> actions = actions_;
  runInBackground<Answer>(
      [actions, mission, timeout_s]()
      {
        Answer answer;
        std::string message;
        answer.success = actions && actions->call(kMissionActions[mission], &message, timeout_s);
        answer.text = (answer.success ? "" : "refused: ") + message;
        return answer;
      },
      [service, mission](OperatorPanel& panel, const Answer& answer)
      {
        panel.showAnswer(mission, QString::fromStdString(service + ": " + answer.text),
                         answer.success);
      });
}

void OperatorPanel::showAnswer(Mission mission, const QString& text, bool success)
{
  mission_buttons_[mission]->setEnabled(true);
  answer_label_->setText(coloured(text, success ? "green" : "red"));
  ROS_INFO("surface_teleop/OperatorPanel: %s", text.toStdString().c_str());
}

void OperatorPanel::onCandidate(const SurfaceCandidate::ConstPtr& msg)
{
  // Each new detection in the log as the box shows it (again after a re-subscription; the
  // stand-off box redraws the same one without a line).
  if (!last_candidate_ || last_candidate_->id != msg->id)
  {
    const std::string shown = msg->type == SurfaceCandidate::TYPE_NONE
                                  ? msg->status
                                  : "candidate " + std::to_string(msg->id) + ": " + msg->status;
    ROS_INFO("surface_teleop/OperatorPanel: Detected cylinder: %s", shown.c_str());
  }
  last_candidate_ = msg;
  const bool found = msg->type != SurfaceCandidate::TYPE_NONE;
  if (found && !standoff_set_by_operator_)
  {
    const QSignalBlocker block(standoff_box_);
    standoff_box_->setValue(msg->default_standoff);
  }
  const QString status = QString::fromStdString(msg->status);
  candidate_status_label_->setText(found ? QString("candidate %1").arg(msg->id)
                                         : coloured(status, "black"));
  accept_button_->setEnabled(found && msg->good_fit);
  reject_button_->setEnabled(found);
  if (!found)
  {
    candidate_structure_label_->setText("-");
    candidate_fit_label_->setText("-");
    candidate_surface_label_->setText("-");
    return;
  }
  const double standoff = standoff_box_->value();
  if (msg->type == SurfaceCandidate::TYPE_CYLINDER)
  {
    candidate_structure_label_->setText(
        QString("%1, axis (%2, %3) m, r %4 m%5")
            .arg(msg->shape == SurfaceCandidate::SHAPE_SQUARE ? "square" : "round")
            .arg(msg->axis_point.x, 0, 'f', 2)
            .arg(msg->axis_point.y, 0, 'f', 2)
            .arg(msg->radius, 0, 'f', 3)
            .arg(msg->shape == SurfaceCandidate::SHAPE_SQUARE ? " (circumscribed)" : ""));
    candidate_surface_label_->setText(QString("cylinder r %1 m, h %2 m from z %3 m")
                                          .arg(msg->radius + standoff, 0, 'f', 2)
                                          .arg(msg->surface_height, 0, 'f', 1)
                                          .arg(msg->surface_point.z, 0, 'f', 1));
  }
  else
  {
    candidate_structure_label_->setText(QString("facade %1 m x %2 m, centre (%3, %4, %5) m")
                                            .arg(msg->width, 0, 'f', 1)
                                            .arg(msg->plane_height, 0, 'f', 1)
                                            .arg(msg->centre.x, 0, 'f', 2)
                                            .arg(msg->centre.y, 0, 'f', 2)
                                            .arg(msg->centre.z, 0, 'f', 2));
    candidate_surface_label_->setText(QString("plane %1 m in front, %2 m x %3 m")
                                          .arg(standoff, 0, 'f', 2)
                                          .arg(msg->width, 0, 'f', 1)
                                          .arg(msg->plane_height, 0, 'f', 1));
  }
  // A poor fit is shown as such, and Accept stays disabled (the detector refuses it too).
  const QString fit = QString("%1 % inliers of %2 points, RMS %3 cm")
                          .arg(100.0 * msg->inlier_share, 0, 'f', 0)
                          .arg(msg->points)
                          .arg(100.0 * msg->rms_residual, 0, 'f', 1);
  candidate_fit_label_->setText(msg->good_fit ? coloured(fit, "green")
                                              : coloured("POOR: " + fit, "red"));
}

void OperatorPanel::decideCandidate(bool accept)
{
  if (!last_candidate_)
    return;
  const std::string service = detector_ns_ + (accept ? "/accept" : "/reject");
  const std::uint32_t id = last_candidate_->id;
  const double standoff = standoff_box_->value();
  const double timeout_s = service_timeout_s_;
  accept_button_->setEnabled(false);
  reject_button_->setEnabled(false);
  candidate_answer_label_->setText(QString::fromStdString(service + ": calling..."));
  struct Answer
  {
    bool success = false;
    std::string text;
  };
  runInBackground<Answer>(
      [service, id, standoff, timeout_s, accept]()
      {
        Answer answer;
        if (!ros::service::waitForService(service, static_cast<int32_t>(1000.0 * timeout_s)))
        {
          answer.text =
              "not available within " + std::to_string(static_cast<int>(timeout_s)) + " s";
          return answer;
        }
        bool called = false;
        if (accept)
        {
          AcceptCandidate srv;
          srv.request.id = id;
          srv.request.standoff = standoff;
          called = ros::service::call(service, srv);
          answer.success = srv.response.success;
          answer.text = srv.response.message;
        }
        else
        {
          std_srvs::Trigger srv;
          called = ros::service::call(service, srv);
          answer.success = srv.response.success;
          answer.text = srv.response.message;
        }
        if (!called)
          answer.text = "call failed (connection lost?)";
        else if (!answer.success)
          answer.text = "refused: " + answer.text;
        return answer;
      },
      [service](OperatorPanel& panel, const Answer& answer)
      {
        panel.showCandidateAnswer(QString::fromStdString(service + ": " + answer.text),
                                  answer.success);
      });
}

void OperatorPanel::showCandidateAnswer(const QString& text, bool success)
{
  candidate_answer_label_->setText(coloured(text, success ? "green" : "red"));
  ROS_INFO("surface_teleop/OperatorPanel: %s", text.toStdString().c_str());
  if (last_candidate_)
    onCandidate(last_candidate_);
}

void OperatorPanel::fetchSurfaceParameters()
{
  // The controller keeps its surface in ~surface (rewritten by set_surface); a type that does
  // not match the status means the parameter is from another controller run.
  const std::string param = controller_ns_ + "/surface";
  const QString expected = surfaceName(shown_surface_type_);
  runInBackground<std::string>(
      [param, expected]()
      {
        XmlRpc::XmlRpcValue surface;
        if (!ros::param::get(param, surface) ||
            surface.getType() != XmlRpc::XmlRpcValue::TypeStruct)
          return std::string("not published (") + param + ")";
        std::ostringstream out;
        out.precision(3);
        if (surface.hasMember("type") &&
            surface["type"].getType() == XmlRpc::XmlRpcValue::TypeString &&
            static_cast<std::string>(surface["type"]) != expected.toStdString())
          return std::string("set at run time; not published");
        bool first = true;
        for (const auto& member : surface)
        {
          if (member.first == "type")
            continue;
          out << (first ? "" : ", ") << member.first << " ";
          formatValue(member.second, out);
          first = false;
        }
        return out.str();
      },
      [](OperatorPanel& panel, const std::string& text)
      { panel.showSurfaceParameters(QString::fromStdString(text)); });
}

void OperatorPanel::showSurfaceParameters(const QString& text)
{
  surface_parameters_label_->setText(text);
}

}  // namespace rviz_plugins
}  // namespace surface_teleop

PLUGINLIB_EXPORT_CLASS(surface_teleop::rviz_plugins::OperatorPanel, rviz::Panel)
