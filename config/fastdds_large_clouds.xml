<?xml version="1.0" encoding="UTF-8"?>
<!--
  Fast DDS profile for large PointCloud2 topics (87 k to 2 M points, 2 to 44 MB a cloud) on one
  host, best effort (the segmenter's default input QoS, sensor_data).

  Why: with Fast DDS' built-in transports a cloud bigger than the 512 KiB shared-memory segment
  goes out as ~64 KB UDP fragments; best effort, one fragment dropped by a full socket buffer
  (212 KiB by default on Linux) loses the whole cloud. Measured on loopback, 120 k points at
  10 Hz: 7 of 50 clouds arrived with the defaults (see docs/node.md, Large clouds over DDS).

  What: a shared-memory transport whose segment holds the biggest cloud the node accepts
  (volmap_ros.sync.MAX_CLOUD_POINTS = 2 M points x 22 bytes = 44 MB, plus room for a few in
  flight), and UDP sockets with 4 MiB buffers for peers on other hosts (the kernel caps them at
  net.core.rmem_max / wmem_max: raise those to match, e.g. sysctl -w net.core.rmem_max=4194304).

  Use it for every process of the rig (drivers, segmenter, recorders), not the segmenter alone:
    export FASTDDS_DEFAULT_PROFILES_FILE=$(ros2 pkg prefix volmap_ros)/share/volmap_ros/config/fastdds_large_clouds.xml
    export FASTRTPS_DEFAULT_PROFILES_FILE=$FASTDDS_DEFAULT_PROFILES_FILE   # Fast DDS 2.x (Jazzy)
  /dev/shm must hold a segment per process (Docker's default 64 MB does not: run containers with
  shm_size of 1 GB or more, or ipc: host).
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>volmap_shm</transport_id>
        <type>SHM</type>
        <segment_size>100663296</segment_size>
        <port_queue_capacity>1024</port_queue_capacity>
        <maxMessageSize>100663296</maxMessageSize>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>volmap_udp</transport_id>
        <type>UDPv4</type>
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="volmap_large_clouds" is_default_profile="true">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>volmap_shm</transport_id>
          <transport_id>volmap_udp</transport_id>
        </userTransports>
      </rtps>
    </participant>
  </profiles>
</dds>
