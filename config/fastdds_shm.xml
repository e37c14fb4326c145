<?xml version="1.0" encoding="UTF-8"?>
<!--
  vs_ros: Fast DDS profile for the node processes that `vs-ros run` starts.

  A shared-memory transport whose segment (32 MB) holds several whole camera frames, so a
  1280x720 image crosses between processes on one machine in one piece instead of being
  fragmented over the default transports (docs/PERFORMANCE.md). The built-in transports stay
  enabled, so these processes still talk to every other participant (UDP, default SHM).

  The launcher sets FASTRTPS_DEFAULT_PROFILES_FILE to this file for its child processes only,
  and only when neither FASTRTPS_DEFAULT_PROFILES_FILE nor FASTDDS_DEFAULT_PROFILES_FILE is
  set. Opt out with VS_ROS_FASTDDS_PROFILE=0.
-->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>vs_ros_shm_big</transport_id>
      <type>SHM</type>
      <segment_size>33554432</segment_size>
      <maxMessageSize>16777216</maxMessageSize>
    </transport_descriptor>
  </transport_descriptors>
  <participant profile_name="vs_ros_shm_big_participant" is_default_profile="true">
    <rtps>
      <userTransports>
        <transport_id>vs_ros_shm_big</transport_id>
      </userTransports>
      <useBuiltinTransports>true</useBuiltinTransports>
    </rtps>
  </participant>
</profiles>
