<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>tcs_identifier</name>
  <version>0.1.0</version>
  <description>Online adaptive identification of two-channel and interconnected control systems: simulated plants, an identifier node, offline replay from CSV and rosbag2.</description>
  <maintainer email="tcs-identifier@example.com">tcs_identifier developers</maintainer>
  <license>Apache-2.0</license>

  <!-- One line per imported package (tcs_identifier/, launch/); rosdep keys for the rest. -->
  <exec_depend>rclpy</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>lifecycle_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <!-- version_gte: the lowest supported versions, the lower bounds of requirements.txt
       (constraints-lowest.txt, README "Supported versions"; test/test_versions.py). -->
  <exec_depend version_gte="1.26.4">python3-numpy</exec_depend>
  <exec_depend version_gte="6.0.1">python3-yaml</exec_depend>
  <exec_depend version_gte="0.59.0">python3-numba</exec_depend>
  <!-- numba's np.linalg (the rls law) calls LAPACK through scipy -->
  <exec_depend version_gte="1.11.4">python3-scipy</exec_depend>
  <!-- matplotlib: no version_gte; the lowest tested is 3.7.3 (the lowest with a Python 3.12
       wheel), Ubuntu 24.04 has 3.6.3 (untested; only tcs-report and tcs-demo report draw). -->
  <exec_depend>python3-matplotlib</exec_depend>
  <!-- rosbags (bag support) is not declared: its only rosdep key is python3-rosbags-pip,
       which a binary buildfarm cannot resolve.  Without it the package works on CSV data
       and live topics, and the bag features say "bag support needs rosbags: pip install
       rosbags" (docs/release.md); requirements.txt installs it. -->

  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>launch_testing</test_depend>
  <test_depend>python3-hypothesis</test_depend>
  <test_depend>python3-packaging</test_depend>
  <test_depend>python3-mujoco-pip</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-pytest-timeout</test_depend>
  <test_depend>python3-xmlschema</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
